# The paper's scale: every knob that differs from params.yaml's CPU defaults, in one place.
# Run it with `python tools/run_profile.py profiles/paper.yaml` (a `dvc exp run` with these as
# -S overrides, so DVC tracks them and `dvc exp show` lists them). Needs GPUs.

generate:
  jacquard_size_px: 1024        # Jacquard's own image size

# both budgets at the paper's: 50 rounds x 5 local epochs at 224 px, over three seeds
study_budget:
  seeds: [0, 1, 2]
  size_px: 224                  # GR-ConvNet's reference input
  rounds: 50                    # the paper's R
  local_epochs: 5               # the paper's E
  lr_decay: 1.0                 # GR-ConvNet's reference Adam has no schedule
  evaluate_every: 5
sweep_budget:
  seeds: [0, 1, 2]
  size_px: 224
  rounds: 50
  local_epochs: 5
  lr_decay: 1.0
  evaluate_every: 5

calibration:
  short_rounds: 12              # leave-one-category-out and the transfer: a quarter of the rounds

prepare:
  cornell_crop_px: 300

model:
  channel_size: 32              # GR-ConvNet's reference width
  dropout: 0.1                  # its reference dropout
  quality_sigma_px: 2.0         # GG-CNN / GR-ConvNet's post-processing filter
  alexnet_input_px: 224
  alexnet_hidden: 4096          # torchvision's AlexNet
  resnet50_input_px: 224
  resnet50_width: 64            # torchvision's ResNet-50

train:
  batch_size: 8                 # GR-ConvNet's reference batch
  lr: 0.001                     # GR-ConvNet's reference Adam learning rate

regressors:                     # AlexNet and ResNet-50 at the same budget
  local_epochs: 5
  batch_size: 8

distill:
  steps: 32                     # 32 x 32 = 1024 server images a round: one pass over Exp 2's
  batch_size: 32                # 1008 (the default, 4 x 16 = 64, is 1/16 of one)

fogl:                           # its Step-1 cap: half the rounds (fogl.step1_max_share), 25
  aux_eval_images: 0            # FOGL-l scores every server image

pretrain:
  epochs: 50                    # GR-ConvNet's reference training length
