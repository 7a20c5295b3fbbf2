mkp_agent(repulsion CLASS mkp::agents::RepulsionCore ORDER 10 RATE 1
  DESCRIPTION "repulsion: moves the trunk (x, y, theta) along -grad of the collision-line length between all manikin members and the environment")
