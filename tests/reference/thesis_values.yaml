# Headline numbers stated in the thesis, with their sections.  These are
# references for comparison (tests and the reproduction report), never inputs
# to any computation.
figB_1:
  det_min: {value: 0.859, section: "Appendix B, Figure B.1 (minimum of det H for Table 5.1)"}
fig6_2:
  resonance_rad_s: {value: 12.0, section: "6.4: 'resonant frequency ... approximately 12 rad/sec from Figure 6.2'"}
manip_hinf:
  gamma: {value: 0.9877, section: "5.4.1"}
  order: {value: 10, section: "5.4.1"}
  settling_time_s: {value: 7.0, section: "5.4.1, Figure 5.7"}
manip_mu:
  order: {value: 36, section: "5.4.2"}
  mu_peak: {value: 1.28, section: "5.4.2, Figure 5.13 (at 4.94 rad/s)"}
  rp_mu_peak: {value: 1.45, section: "5.4.2, Figure 5.14 (at 0.17 rad/s)"}
manip_lpv:
  gamma: {value: 1.87, section: "5.4.3 (polytopic, 8 vertices, 12 states)"}
rtac_hinf:
  gamma: {value: 0.735, section: "6.3"}
  settling_time_s: {value: 2.0, section: "6.3, Figure 6.6"}
rtac_gs:
  gamma: {value: 2.9, section: "6.4.1"}
  order: {value: 6, section: "6.4.1"}
missile_gs:
  gamma: {value: 0.33, section: "7.3.1"}
  order: {value: 6, section: "7.3.1"}
  settling_time_s: {value: 0.5, section: "7.3.2 (specification, trajectory 1)"}
