# The paper's scale: every knob that differs from params.yaml's CPU defaults, in one place.
# Run it with `python tools/run_profile.py profiles/paper.yaml` (a `dvc exp run` with these as
# -S overrides, so DVC tracks them and `dvc exp show` lists them). Needs GPUs.

generate:
  jacquard_size_px: 1024        # Jacquard's own image size

prepare:
  size_px: 224                  # GR-ConvNet's reference input
  cornell_crop_px: 300

model:
  channel_size: 32              # GR-ConvNet's reference width
  dropout: 0.1                  # its reference dropout
  quality_sigma_px: 2.0         # GG-CNN / GR-ConvNet's post-processing filter
  alexnet_input_px: 224
  alexnet_hidden: 4096          # torchvision's AlexNet
  resnet50_input_px: 224

train:
  rounds: 50                    # the paper's R
  local_epochs: 5               # the paper's E
  batch_size: 8                 # GR-ConvNet's reference batch
  lr: 0.001                     # GR-ConvNet's reference Adam learning rate
  lr_decay: 0.966               # the default schedule stretched to 50 rounds: 0.75^6 = 0.178
                                # over 6 rounds, 0.966^50 = 0.177 over 50

regressors:                     # AlexNet and ResNet-50 at the same budget
  rounds: 50
  local_epochs: 5
  batch_size: 8
  step1_max_rounds: 25

distill:
  steps: 32                     # 32 x 32 = 1024 server images a round: one pass over Exp 2's
  batch_size: 32                # 1008 (the default, 4 x 16 = 64, is 1/16 of one)

fogl:
  step1_max_rounds: 25          # half the rounds; the rule ends Step 1 after 4 at gamma = 3
  aux_eval_images: 0            # FOGL-l scores every server image

pretrain:
  epochs: 50                    # GR-ConvNet's reference training length
