mkp_agent(visibility CLASS mkp::agents::VisibilityCore ORDER 20 RATE 1
  DESCRIPTION "visibility: keeps the faceted vision cone (eye -> target) free of obstacles along -grad of its collision-line criterion on the trunk and the head, and widens/shrinks the cone")
