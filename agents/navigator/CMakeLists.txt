mkp_agent(navigator CLASS mkp::agents::NavigatorCore ORDER 5 RATE 1
  DESCRIPTION "navigator: finds viewing spots round the target (with a reach: reach spots, where a whole-body reach pose holds) and a collision-free route to the nearest reachable one for the manikin's body (A* over a floor grid), and proposes it as intermediate targets and a standing spot, and walks the manikin along it; replans when the agents stall, the manikin leaves the route, or the target or delta change. Options: --cell M (0.1), --stall-ticks N (200), --off-route M (0.75)"
  SOURCES navigator_plan.cpp navigator_route.cpp
  LIBS mkp::comfort mkp::collision)
