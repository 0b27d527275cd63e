%YAML:1.0
# Fisheye camera in the camodocal/VINS-Mono KANNALA_BRANDT format, with parameters of the order of
# the TUM VI 512x512 equidistant calibration (~190 deg field of view: corners see > 90 deg off axis).
model_type: KANNALA_BRANDT
camera_name: fisheye_cam0
image_width: 512
image_height: 512
projection_parameters:
   k2: 3.4823894e-03
   k3: 7.1503484e-04
   k4: -2.0532361e-03
   k5: 2.0293674e-04
   mu: 1.9097848e+02
   mv: 1.9097331e+02
   u0: 2.5493171e+02
   v0: 2.5689744e+02
