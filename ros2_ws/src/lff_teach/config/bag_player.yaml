# The bag player's parameters with their defaults (`bag` has none and must be given):
#     ros2 run lff_teach bag_player --ros-args --params-file <this file> -p bag:=PATH
# `ros2 bag play PATH [-r R] [-l] [--topics T ...] [--clock]` runs it with those values.
/**:
  ros__parameters:
    rate: 1.0                     # playback speed; 0: no timing, all at once on reliable
                                  # publishers deep enough to hold every message
    loop: false                   # play again and again until Ctrl-C
    topics: []                    # topics to play; empty: all (rcl reads [] as "not set")
    publish_clock: false          # publish /clock (rosgraph_msgs/Clock) from the bag time
    wait_for_subscribers: 2.0     # [s] before playing, wait up to this long for every topic
                                  # to have a subscriber; 0: start at once
    start_delay: 1.0              # [s] more after that: a subscriber may match the player's
                                  # publishers later than they match it (discovery is not
                                  # symmetric) and would lose what is sent meanwhile
