mkp_agent(head_orientation CLASS mkp::agents::HeadOrientationCore ORDER 30 RATE 1
  DESCRIPTION "head_orientation: aims the vision axis y_s at the target with alpha_b and theta_b within the joint limits; beyond a limit it turns the trunk (yaw) or steps back (pitch)")
