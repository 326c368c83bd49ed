# The EuRoC MAV's own airframe in its stereo cameras' raw 752x480 images (the same rig in every EuRoC sequence),
# for `parallax-cli run --self-mask` and `export --self-mask`. Drawn by hand on V1_01_easy, frames 65-94, with a
# margin of about 5 px towards the scene: the white shell along the bottom of cam1's view, rising to the right, and
# its corner at the bottom right of cam0's (outside the rectified view at rectify.alpha 0; `info` shows what each
# rectified view loses). Each polygon is a flat list x0, y0, x1, y1, ... in raw image px.
image_width: 752
image_height: 480
self_mask_left:
  - [520, 480, 600, 457, 680, 437, 752, 414, 752, 480]
self_mask_right:
  - [0, 467, 100, 463, 200, 455, 300, 444, 400, 436, 500, 425, 600, 406, 700, 384, 752, 369, 752, 480, 0, 480]
