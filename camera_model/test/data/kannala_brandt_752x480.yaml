%YAML:1.0
# Wide-angle (~150 deg diagonal) Kannala-Brandt camera of EuRoC image size, realistic coefficients.
model_type: KANNALA_BRANDT
camera_name: wide_cam
image_width: 752
image_height: 480
projection_parameters:
   k2: -1.2e-02
   k3: 4.5e-03
   k4: -1.8e-03
   k5: 2.5e-04
   mu: 3.0e+02
   mv: 2.998e+02
   u0: 3.74e+02
   v0: 2.41e+02
