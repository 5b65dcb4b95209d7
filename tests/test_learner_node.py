"""The learner node over DDS, started through `ros2 run`."""
from lff_msgs.msg import ModelStatus
from lff_msgs.srv import QueryVelocity
from lff_learner.nodes.learner import STATUS_QOS


def test_query_before_fit_says_no_model(ros, launch):
    launch.run("lff_learner", "learner", wait_node="learner")
    status = ros.subscribe(ModelStatus, "/learner/status", STATUS_QOS, wait_for_publishers=1)
    client = ros.client(QueryVelocity, "/learner/query_velocity")
    reply = ros.call(client, QueryVelocity.Request(position=[0.1]))
    assert not reply.ok
    assert "no model" in reply.message
    assert reply.velocity.tolist() == [] if hasattr(reply.velocity, "tolist") else not reply.velocity
    # transient local: a late subscriber still gets the not-fitted status
    first = status.wait_for(1)[0]
    assert not first.fitted
