%YAML:1.0
# OCamCalib-style calibration of a 190 deg fisheye on a 1280x960 sensor (image circle ~480 px),
# in the original VINS-Mono's SCARAMUZZA layout (all 20 inverse coefficients, unused ones 0).
# The forward polynomial was fit to an equidistant-like lens (angle ~ rho / 290 px); the inverse
# polynomial is the toolbox-style least-squares fit of rho(theta) over the image (max 0.001 px).
model_type: SCARAMUZZA
camera_name: omni_fisheye
image_width: 1280
image_height: 960
poly_parameters:
   p0: -2.9029497e+02
   p1: 0.0
   p2: 1.2528045e-03
   p3: -7.3795056e-07
   p4: 2.3313972e-09
inv_poly_parameters:
   p0: 4.5533499220e+02
   p1: 2.9145727158e+02
   p2: 1.5576103063e+01
   p3: 3.3266393439e+01
   p4: 2.3822554939e+01
   p5: 4.2692206597e+00
   p6: 5.2005657768e+00
   p7: 1.0141100013e+01
   p8: 5.5995169257e+00
   p9: 9.8927526986e-01
   p10: 0.0
   p11: 0.0
   p12: 0.0
   p13: 0.0
   p14: 0.0
   p15: 0.0
   p16: 0.0
   p17: 0.0
   p18: 0.0
   p19: 0.0
affine_parameters:
   ac: 1.0012
   ad: 6.0e-04
   ae: -4.5e-04
   cx: 641.2
   cy: 479.6
