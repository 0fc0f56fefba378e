# Every knob of the pipeline. Stages read only their own sections (see dvc.yaml).

seed: 0          # master seed: every random draw (Python, NumPy, torch, each robot) derives from it
r: 1.0           # focus experiment: non-IID ratio (0 = IID, 1.0 = each robot holds only its category)

data:
  # Cornell-layout folder the pipeline reads. The default is the synthetic benchmark written by the
  # generate stage; point it at a real Cornell folder (01..10/, z.txt) to use the real dataset.
  cornell_dir: data/raw/synthetic-cornell
  jacquard_dir: data/raw/synthetic-jacquard
  category_map: ""          # CSV object_name,large_category,small_category; "" = shipped Table I map
  jacquard_depth: perfect   # perfect | stereo

generate:
  cornell_views_per_object: 4    # images per synthetic object instance (Cornell: ~3.7)
  jacquard_objects: 100
  jacquard_scenes_per_object: 2
  workers: 2

prepare:
  size_px: 32              # working resolution (paper scale: 224)
  cornell_crop_px: 240     # square crop around the grasps in the 640x480 image (paper scale: 300)
  jacquard_crop_px: 512    # in the 1024x1024 Jacquard image

partition:
  n_robots: 20
  test_fraction: 0.2
  val_fraction: 0.1
