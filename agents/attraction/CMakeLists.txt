mkp_agent(attraction CLASS mkp::agents::AttractionCore ORDER 40 RATE 3
  DESCRIPTION "attraction: turns the trunk toward the target (floor projection of eye->target) and walks to the standing distance, or onto the current intermediate target; ignores obstacles")
