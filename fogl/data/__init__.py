"""Data: Cornell / Jacquard layouts, the synthetic benchmark, Table I categories, prepared tensors,
partitions, augmentation."""
