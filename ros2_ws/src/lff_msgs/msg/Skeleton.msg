# One frame of a tracked human skeleton (e.g. an RGB-D skeleton tracker at 30 fps).

std_msgs/Header header                 # stamp: capture time; frame_id: the sensor frame
string[] joint_names                   # tracker joint names, e.g. neck, right_shoulder, right_elbow, right_hand
geometry_msgs/Point[] positions        # joint positions (m, sensor frame), same order as joint_names
float32[] confidence                   # tracking confidence per joint, 0 (lost) .. 1 (certain)
