# The skeleton demonstrator's parameters with their defaults:
#     ros2 run lff_teach skeleton_demonstrator --ros-args \
#         --params-file <share>/lff_teach/config/skeleton_demonstrator.yaml
# (or this file from the source tree). "/**" applies them whatever the node is renamed to.
/**:
  ros__parameters:
    seed: 0                       # seed of the 12 synthetic actors and their 36 throws
    actor: 0                      # 1-12; 0: every actor
    repetition: 0                 # 1-3; 0: every repetition
    topic: /skeleton              # lff_msgs/Skeleton, 30 fps
    task: nao_basket              # StartDemo.task of each take
    teach_node: teach             # one take per throw; empty: just stream
    view_topic: ""                # the teach node's mapped frames; empty: /<teach_node>/nao_joint_states
    stamp_origin: 0.0             # 0: frames stamped with the clock; > 0: origin [s] + the throw's time
    min_confidence: 0.5           # the teach node's: which frames it maps (the stop waits for the last)
    settle: 1.0                   # [s] longest wait for the teach node to map the last frame
    timeout: 30.0                 # [s] for each wait (subscribers, services)
