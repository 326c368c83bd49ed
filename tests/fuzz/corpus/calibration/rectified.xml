<?xml version="1.0"?>
<opencv_storage>
<focal_px>280</focal_px>
<baseline_m>0.12</baseline_m>
<cx>159.5</cx>
<cy>119.5</cy>
<image_width>320</image_width>
<image_height>240</image_height>
</opencv_storage>
