# The heated AprilGrid of models/worlds/calib_room.xml (tools/make_worlds.py):
# 6 x 6 tag36h11 tags with Kalibr's two-bit black border, 0.25 m tags
# (the black square) and 0.075 m gaps.  Kalibr's target format
# (calibration/target.h).
target_type: aprilgrid
tagCols: 6
tagRows: 6
tagSize: 0.25
tagSpacing: 0.3
