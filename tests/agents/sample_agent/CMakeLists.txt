# A sample agent registered the way every agent is (one mkp_agent() call, see agents/CMakeLists.txt),
# kept out of the default set: it proves that a new agent is one folder, and the runtime test of
# proposals runs it as a real process.
mkp_agent(route_scout CLASS mkp::sample::RouteScout NOT_DEFAULT VERSION 0.1
  DESCRIPTION "route_scout: proposes the intermediate targets given by --route X,Y[;X,Y...] once, at its first tick, and optionally a cone half-angle (--cone DEG)")
