# Parameters of `ros2 run lff_teach skeleton_demonstrator` (node skeleton_demonstrator), at their
# defaults. Generated from the node's parameter table by tools/param_files.py.
#   ros2 run lff_teach skeleton_demonstrator --ros-args --params-file $(ros2 pkg prefix lff_teach)/share/lff_teach/config/skeleton_demonstrator.yaml
# An empty list means "the default" that the description gives.
/**:
  ros__parameters:
    # seed of the synthetic actors and throws
    seed: 0
    # actor 1-12; 0: every actor
    actor: 0
    # repetition 1-3; 0: every repetition
    repetition: 0
    # where the frames go
    topic: /skeleton
    # StartDemo.task
    task: nao_basket
    # teach node taking one take per throw; empty: just stream
    teach_node: teach
    # the teach node's mapped frames; empty: /<teach_node>/nao_joint_states
    view_topic: ""
    # 0: stamp frames with the clock; > 0: origin of the throw's own time [s]
    stamp_origin: 0.0
    # the teach node's: which frames it maps
    min_confidence: 0.5
    # longest wait for the teach node to map the last frame before the stop [s]
    settle: 1.0
    # wall time for each wait (subscribers, services) [s]
    timeout: 30.0
