"""The project's task scenes and their monitors, one module per task.

- :mod:`.flipup` -- WAM FlipUp ([GB12] Sect. 4.1, [GB11] Sect. IV-A): flip a foam block on its end;
- :mod:`.basket` -- WAM Basket ([GB12] Sect. 4.1, [GB11] Sect. IV-B): launch a ball with a catapult
  into a basket on the wall;
- :mod:`.nao_basket` -- NAO basket throw ([MRM13] Sect. VI): throw a ball into a basket 0.40 m in
  front of the robot.

Each task is 1-D (one controlled joint, every other joint holds) and names its scripted
attempts (:mod:`.scripted`): a minimum-jerk motion from the task's start to a fixed end
position, too slow, inside the success window, or too fast. ``docs/tasks.md`` documents how
wide each success window is (``tools/task_window.py`` measures it).

The registry (:func:`lff_sim_bridge.task.get_task`) imports every module of this package on
its first lookup, which registers the tasks.
"""
