"""Starting a node program: what start-up made is kept out of the garbage collector's reach."""
import gc

from lff_common.ros.startup import start_node


def test_a_started_node_leaves_start_ups_heap_frozen_out_of_the_collector():
    gc.unfreeze()
    made = []

    def make_node():
        made.extend({"start-up": i} for i in range(1000))  # a heap of containers to freeze
        return made

    try:
        assert start_node("startup_test", make_node) is made
        # a full collection in a 500 Hz loop would otherwise scan all of it (tens of ms)
        assert gc.get_freeze_count() >= len(made)
    finally:
        gc.unfreeze()
