"""The experiment runner: every results table from one command.

An experiment is a list of independent jobs, each a pure function of its parameters and its own
seed, and a reducer that turns their results into a table and a figure. ``experiments run NAME``
runs the jobs on a local process pool or a Ray cluster, stores each result as it arrives (a
rerun skips finished jobs), and writes ``table.md``, ``table.csv`` and ``figure.png``. Nothing
here imports rclpy.

Modules: ``experiment`` (Experiment, Job, Option, Reduction), ``table`` (Table), ``registry``
(register, get, names), ``seeding`` (job_seed), ``store`` (the output directory), ``executors``
(LocalPool, RayCluster), ``runner`` (run_experiment), ``cli`` (the command), ``local_cluster``
(a private Ray cluster on 127.0.0.1 for tests and benchmarks), ``selfcheck`` (the shipped check).
"""
