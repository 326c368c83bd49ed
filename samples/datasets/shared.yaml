# The public scenes in ../shared/data (beside the checkout), for `parallax-cli eval --dataset`.
# Encodings and ranges from each dataset's README. group: quality targets are stated per group. calibration: the
# whole pipeline's classes and sectors are scored against truth derived from the scene's ground truth too.
root: ../../../shared/data
scenes:
  - {name: tsukuba, group: middlebury, left: middlebury2001/tsukuba/im3.png, right: middlebury2001/tsukuba/im4.png,
     gt: middlebury2001/tsukuba/disp3.pgm, scale: 16, num_disparities: 16}
  - {name: venus, group: middlebury, left: middlebury2001/venus/im2.png, right: middlebury2001/venus/im6.png,
     gt: middlebury2001/venus/disp2.pgm, scale: 8, num_disparities: 20}
  - {name: teddy, group: middlebury, left: middlebury2003/teddy/im2.png, right: middlebury2003/teddy/im6.png,
     gt: middlebury2003/teddy/disp2.png, scale: 4, num_disparities: 64}
  - {name: teddyH, group: middlebury, left: middlebury_eval3/TeddyH/im0.png, right: middlebury_eval3/TeddyH/im1.png,
     gt: middlebury_eval3/TeddyH/disp0GT.pfm, num_disparities: 128}
  - {name: aloe, group: middlebury, left: opencv_samples/aloe/aloeL.jpg, right: opencv_samples/aloe/aloeR.jpg,
     gt: opencv_samples/aloe/aloeGT.png, scale: 1, num_disparities: 224}
  - {name: kitti_000005, group: kitti, left: kitti2015/000005_10/stereo_left.png, right: kitti2015/000005_10/stereo_right.png,
     gt: kitti2015/000005_10/gt_disparity.png, scale: 256, num_disparities: 128, calibration: kitti2015/000005_10/Calib.txt}
