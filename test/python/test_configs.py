"""The shipped configs: euroc_config_no_extrinsic.yaml (for euroc_no_extrinsic_param.launch) must
stay euroc_config.yaml with an unknown extrinsic, so a change to one config cannot silently miss
the other; and every config a launch file names exists."""
import os
import re

import cv2
import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
CONFIG_DIR = os.path.join(REPO, "config", "euroc")
EXTRINSIC_KEYS = {"estimate_extrinsic", "extrinsicRotation", "extrinsicTranslation"}


def read_config(name):
    storage = cv2.FileStorage(os.path.join(CONFIG_DIR, name), cv2.FILE_STORAGE_READ)
    assert storage.isOpened(), name
    values = {}
    for key in storage.root().keys():
        node = storage.getNode(key)
        if node.isMap():  # distortion_parameters, projection_parameters
            values[key] = {k: node.getNode(k).real() for k in node.keys()}
        elif node.isString():
            values[key] = node.string()
        elif node.isReal() or node.isInt():
            values[key] = node.real()
        else:
            values[key] = np.asarray(node.mat()).tolist()
    return values


def test_no_extrinsic_config_differs_only_in_the_extrinsic():
    with_extrinsic = read_config("euroc_config.yaml")
    without = read_config("euroc_config_no_extrinsic.yaml")
    assert set(with_extrinsic) == set(without)
    differing = {k for k in with_extrinsic if with_extrinsic[k] != without[k]}
    assert differing <= EXTRINSIC_KEYS, "configs differ beyond the extrinsic: %s" % (
        sorted(differing - EXTRINSIC_KEYS))
    assert with_extrinsic["estimate_extrinsic"] == 0
    assert without["estimate_extrinsic"] == 2


def test_launch_files_name_existing_configs():
    launch_dir = os.path.join(REPO, "vins_estimator", "launch")
    named = 0
    for name in sorted(os.listdir(launch_dir)):
        text = open(os.path.join(launch_dir, name)).read()
        for config in re.findall(r"config/euroc/([\w.]+\.yaml)", text):
            named += 1
            assert os.path.isfile(os.path.join(CONFIG_DIR, config)), "%s names %s" % (name, config)
    assert named >= 2
