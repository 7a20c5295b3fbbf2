mkp_agent(comfort CLASS mkp::agents::ComfortCore ORDER 50 RATE 5
  DESCRIPTION "comfort: once the target is seen, proposes standing spots nearby (closer, farther, round the target) from which the head posture is more comfortable (task viewing distance, then ISO 11226 head/neck zones, then joint-range discomfort) while the target stays visible"
  LIBS mkp::comfort)
