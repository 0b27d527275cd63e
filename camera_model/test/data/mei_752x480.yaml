%YAML:1.0
# Unified (MEI) model of a wide-angle lens on a 752x480 sensor: xi ~ 1 with strong radial-tangential
# distortion, as Kalibr/camodocal omni-radtan calibrations of such lenses give.
model_type: MEI
camera_name: omni_cam
image_width: 752
image_height: 480
mirror_parameters:
   xi: 9.5e-01
distortion_parameters:
   k1: -2.5e-01
   k2: 6.0e-02
   p1: 3.0e-04
   p2: -2.0e-04
projection_parameters:
   gamma1: 4.70e+02
   gamma2: 4.69e+02
   u0: 3.67e+02
   v0: 2.48e+02
