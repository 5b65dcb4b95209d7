# Parameters of `ros2 run lff_teach bag_player` (node bag_player), at their
# defaults. Generated from the node's parameter table by tools/param_files.py.
#   ros2 run lff_teach bag_player --ros-args --params-file $(ros2 pkg prefix lff_teach)/share/lff_teach/config/bag_player.yaml
# An empty list means "the default" that the description gives.
/**:
  ros__parameters:
    # the rosbag2 directory to play (required)
    bag: ""
    # speed; 0: no timing, all at once
    rate: 1.0
    # play again until Ctrl-C
    loop: false
    # topics to play; empty: all
    topics: []
    # publish /clock with each message's log time
    publish_clock: false
    # wait at most this long for every topic to have a subscriber [s]
    wait_for_subscribers: 2.0
    # then wait this long before the first message [s]
    start_delay: 1.0
