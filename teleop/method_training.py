"""The synthetic session (an emg_source scenario) each trainable method is trained on: Methods
1 and 2 the paper's protocol, Method 3 the wrist MVC holds, Method 4 the grasp poses."""

TRAINING = {
    "hybrid": "training",
    "pca": "training",
    "matrone": "wrist",
    "pose_force": "pose_training",
}
