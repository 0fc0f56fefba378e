"""The federated simulator: robot side (local training, evaluating received models), server side
(aggregation, distillation), plain messages between them, and one round loop for every algorithm."""
