# Every knob of the pipeline. Stages read only their own sections (see dvc.yaml).

# Two training budgets: how long the robots train, at what working resolution, over which seeds
# (a seed deals the partition, test set included, and draws the initial model and every training
# step). Every other setting below is shared. On two CPU cores the paper's grid does not fit at a
# budget where FedAvg converges, so the paper's question is asked at the study budget and the
# five tables run at the sweep budget; profiles/paper.yaml sets both to the paper's 50 x 5.
# Both were chosen on the calibration draw by the rules of fogl/studies/budgets.py, from Oracle and
# FedAvg figures alone (every candidate tried: reports/budget_candidates.json, rendered in
# reports/calibration.md).
study_budget:        # the focus experiment (dvc exp run -S r=...) and the studies (studies/dvc.yaml)
  seeds: [0, 1, 2, 3, 4, 5]  # as many as the premise study's 75 min hold (at least five)
  size_px: 32        # working resolution (paper scale: 224)
  rounds: 10         # communication rounds R (paper: 50); 10 x 8 is the admissible candidate
  local_epochs: 8    # local epochs E per round (paper: 5) whose FedAvg drop IID - r = 1.0 comes
                     # closest to the paper's 37.8 (+16.6 points, FedAvg IID 76.8 % against an
                     # Oracle of 90.3 %, three seeds), the premise study in about 72 min
  lr_decay: 1.0      # the learning rate x this every round (1.0: constant, as the paper's)
  evaluate_every: 4  # test accuracy every k rounds (and at the last): rounds 4, 8, 10
sweep_budget:        # the five table stages of dvc repro
  seeds: [0]         # one: the tables and the focus experiment fit the hour with one seed only
  size_px: 16
  rounds: 6          # 16 px, 6 x 2, lr x 0.75 a round: the highest FedAvg IID (13.5 %, three
  local_epochs: 2    # seeds) whose default dvc repro is estimated within the hour (59 min)
  lr_decay: 0.75
  evaluate_every: 6  # the last round only
# The focus experiment (dvc exp run -S r=0.75 ...): one base algorithm and FOGL on top of it.
r: 1.0               # non-IID ratio (0 = IID, 1.0 = each robot holds only its category)
algorithm: fedavg    # fedavg | fedprox | fednova | feddistill | feddf
scenario: none       # data on the server: none | cornell (its "others") | jacquard
backbone: grconvnet  # grconvnet | alexnet | resnet50
init: scratch        # scratch | cornell | jacquard (pretrained on the server's set)
variant: fogl        # fogl | fogl-l (needs data on the server)

data:
  # Cornell-layout folder the pipeline reads. The default is the synthetic benchmark written by the
  # generate stage; point it at a real Cornell folder (01..10/, z.txt) to use the real dataset.
  # A <cornell_dir>/heldout folder (Cornell layout; the synthetic benchmark writes one) holds more
  # views of its objects, scored with the test split; without one the test split is scored alone.
  cornell_dir: data/raw/synthetic-cornell
  jacquard_dir: data/raw/synthetic-jacquard
  category_map: ""          # CSV object_name,large_category,small_category; "" = shipped Table I map
  jacquard_depth: perfect   # perfect | stereo

generate:
  seed: 0                        # the synthetic benchmark drawn (objects, poses, renders)
  cornell_views_per_object: 4    # images per synthetic object instance (Cornell: ~3.7)
  heldout_views_per_object: 6    # held-out test views per robot-category instance: 184 x 6 = 1104
  jacquard_objects: 360           # 1800 scenes: 10.7x the 168 "others" images, the paper's
  jacquard_scenes_per_object: 5   # ratio of its Jacquard server set to Exp 2's (10.8k / 1008)
  jacquard_size_px: 256           # render size (Jacquard: 1024); 256 px still gives the 32 px
                                  # working images 4x oversampling, on 1/16 of the disk; render
                                  # 1024 px at paper scale (prepare.size_px 224)
  workers: 2

calibration:               # the studies on the calibration draw (studies/dvc.yaml), at the study budget
  generate_seed: 1         # they run on the benchmark drawn with this generator seed, another draw
                           # than generate.seed's (validate refuses the same seed), so they never
                           # train on or score the tables' images
  seeds: [0, 1, 2]         # fewer than the study budget's: the calibration fits an hour with three
  short_rounds: 1          # leave-one-category-out and the transfer matrix (no target, twenty-odd
                           # central models a seed) train this many of the study budget's rounds,
                           # so that the calibration fits an hour
  object_folds: 3          # held-out-object split: the Cornell objects of every category with two
                           # or more objects dealt to this many folds, each object in one fold

prepare:                   # at each budget's size_px
  cornell_crop_px: 200     # square crop around the grasps in the 640x480 image (paper scale: 300)
  jacquard_crop_px: 512    # in Jacquard's 1024 px frame (a smaller render: the same fraction)

partition:
  n_robots: 20
  test_fraction: 0.2
  val_fraction: 0.1

model:
  channel_size: 8          # GR-ConvNet width (paper: 32)
  dropout: 0.0             # before GR-ConvNet's heads
  alexnet_input_px: 64     # torchvision's AlexNet needs >= 63 px (inputs are resized inside the model)
  resnet50_input_px: 32
  resnet50_width: 16       # ResNet-50's bottleneck width per group (torchvision: 64); narrowed so
                           # that Table VI fits the sweep budget's hour (reports/sweep_cost.md)
  alexnet_hidden: 256      # AlexNet's two hidden FC layers (torchvision: 4096); narrowed likewise
  quality_sigma_px: 1.0    # Gaussian filter on the quality map when decoding (paper scale: 2.0)
  jaw_ratio: 0.5           # decoded jaw size / opening (GG-CNN)

train:                     # the budgets set rounds, local epochs and the learning rate's decay
  batch_size: 4
  optimizer: adam          # adam | sgd
  lr: 0.002
  precision: float32       # float32 | bfloat16 (local training's forward pass under CPU bfloat16 autocast:
                           # dvc repro 45 instead of 54 min here, tables a mean 1.9 points lower,
                           # reports/precision.md; only worth it on CPUs with AMX / AVX512-BF16)
  momentum: 0.9            # SGD only
  weight_decay: 0.0
  augment:
    rotation_deg: 180
    zoom_min: 0.9
    zoom_max: 1.15
    shift_px: 2            # random crop: shifts in working pixels

fedprox:
  mu: 0.01

distill:                   # FedDF / FedDistill on the server's auxiliary set
  steps: 4
  batch_size: 16
  lr: 0.001
  gt_weight: 1.0           # FedDistill: weight of the ground-truth loss
  batchnorm: frozen        # frozen: BatchNorm in eval mode while distilling (the robots' running
                           # statistics kept); train: the server's batches update them

server:
  aux_copies: 6            # the server's set is augmented x6: Cornell "others" 168 -> 1008 images
                           # (the paper's Exp 2 size), Jacquard 1800 -> 10800 (its Exp 3 size)

fogl:
  beta: 10                 # elimination patience (percentage points), eq. (2)
  gamma: 3                 # Step 1 ends once one clustering result has been seen more than gamma
                           # times (not necessarily in a row)
  step1_max_share: 0.5     # cap on Step 1: this share of the budget's rounds, rounded down (the
                           # paper's profile: 25 of 50), which always leaves Step 2 a round. When it
                           # ends Step 1, Step 2 drops the robots eliminated in most Step-1 rounds
  views: 4                 # exact views (90-degree turns, mirror images) each validation image is
                           # scored under in the cross-evaluation, 1..8; 4 and 8 leave fewer wrong
                           # eliminations than 1 or 2, alike (reports/fogl_mechanism.md)
  bandwidth: estimate      # mean-shift bandwidth (points), or estimate it:
  bandwidth_quantile: 0.3  #   mean distance to the quantile-th nearest other robot (>= 1st)...
  bandwidth_noise_floor: 2.0  # ...but at least this x the robots' measurement-noise distance
  aux_margin: 10           # eliminate models this many points below the mean on the server set
  aux_chunks: 4            # auxiliary profile: accuracy on this many chunks of the server set
  aux_eval_images: 256     # server images each local model is scored on (fixed, seeded; 0 = all):
                           # all 168 "others" in Exp 2, 256 of the 1800 Jacquard scenes in Exp 3
  light_elimination: auxiliary  # FOGL-l eliminates by the server-set rule (auxiliary) or not (none)
  ensemble: uniform        # uniform | size

regressors:                # Exp 5's AlexNet and ResNet-50: the budget's rounds, their own local
  local_epochs: 1          # epochs and batch (their Oracle at these and other budgets, on the
  batch_size: 16           # calibration draw: reports/backbone_budget.md)

pretrain:
  epochs: 10               # Exp 4: central training on the server's set before federating

compute:
  workers: auto            # backend local: processes running table cells side by side; auto: one
                           # per GPU on a GPU machine, else one per CPU core (at most 8)
  torch_threads: 1         # per worker process
  device: auto             # auto (CUDA where there is a GPU, else the CPU) | cpu | cuda
  deterministic: true      # on CUDA: deterministic kernels, so a seed gives the same numbers
  backend: local           # local: the table cells in a process pool on this machine | ray: as
                           # tasks on a running Ray cluster (docs/cluster.md)
  ray_address: auto        # ray: auto (the cluster this machine is a node of) or host:port

tracking:
  mlflow: true             # log every cell and focus run to MLflow
  uri: ""                  # the tracking store; "": sqlite:///<repo>/mlflow.db (or MLFLOW_TRACKING_URI);
                           # a server, e.g. http://head:5000, for a Ray cluster (docs/cluster.md)
  max_model_mb: 20         # save a cell's final state dicts (DVC output + MLflow artifact) up to this size
