# Every design number of the thesis used by the pipeline, with its source.
# Validated against config/schema.yaml (JSON schema) and by lmicontrol.config.check_config.
# Weights are written as the thesis states them: most are given as inverses
# ("given: inverse"), in zero-pole-gain form (gain, zeros, poles) or as
# polynomials (num, den, descending powers of s).

numerics:
  blas_threads: 1          # pinned in every rule for reproducibility
  random_seed: 20021       # for every random draw (frozen-parameter checks)

plots:
  dpi: 150
  frequency_points: 600

# ----------------------------------------------------------------------------
# Chapter 5: two-link manipulator
# ----------------------------------------------------------------------------
manipulator:
  parameters:              # Table 5.1
    m1: 1.0                # kg, mass of arm 1
    me: 2.0                # kg, mass of arm 2 and load
    I1: 0.12               # kg m^2
    Ie: 0.25               # kg m^2
    l1: 1.0                # m
    lc1: 0.5               # m
    lce: 0.6               # m
    delta_e_deg: 30.0      # deg
  lpv:                     # section 5.4.3
    parameter_bounds:      # Table 5.2: |p_i| <= bound
      p1: [-1.2, 1.2]
      p2: [-6.0, 6.0]
      p3: [-6.0, 6.0]
    prefilter_time_constant: 0.001   # T of (5.4.18)
    spiral:                # Figure 5.24: p = amplitude * exp(-decay t) * trig(omega t)
      amplitudes: [1.2, 6.0, 6.0]
      decay: 10.0
      omega: 100.0
      t_final: 0.5
  determinant_plot:        # Figure B.1
    points: 721

# ----------------------------------------------------------------------------
# Chapter 6: RTAC benchmark
# ----------------------------------------------------------------------------
rtac:
  parameters:              # Table 6.1
    M: 1.3608              # kg, cart mass
    m: 0.096               # kg, arm mass
    e: 0.0592              # m, arm eccentricity
    I: 2.175e-4            # kg m^2, arm inertia
    k: 186.3               # N/m, spring stiffness
    epsilon: 0.200         # coupling parameter (derived; checked against M, m, e, I)
  open_loop_sigma:         # Figure 6.2: d -> [theta z] at theta = pi/4, theta_dot = 0
    theta_deg: 45.0
    omega_range: [0.1, 1000.0]   # rad/s
  gs_parameter_bounds:     # Table 6.2
    p1: [0.1, 1.0]         # cos(theta)
    p2: [-20.0, 20.0]      # theta_dot sin(theta)

# ----------------------------------------------------------------------------
# Chapter 7: missile
# ----------------------------------------------------------------------------
missile:
  parameter_bounds:        # section 7.2
    Z_alpha: [0.5, 4.0]
    M_alpha: [0.0, 106.0]

# ----------------------------------------------------------------------------
# Controller designs (weights and settings per design id)
# ----------------------------------------------------------------------------
designs:
  manip_hinf:              # section 5.4.1
    q2_deg: 180.0
    weights:
      W1: {given: inverse, gain: 1.25, zeros: [-0.007, -0.007], poles: [-0.7826, -0.7826]}
      W2: {given: inverse, gain: 1.0e-4, zeros: [-1.0e+7], poles: [-10.0]}
      W3: {given: inverse, gain: 25.0, zeros: [], poles: [-0.5, -0.5]}
    synthesis: {}          # options of lmicontrol.synthesis.hinf_lmi.hinfsyn_lmi (defaults documented there)
    analysis:
      q2_deg: [0.0, 45.0, 90.0, 135.0, 180.0]   # Figures 5.8-5.10: q2 values not given in the thesis
      step_amplitude: [0.01, 0.01]              # rad, Figure 5.7
      step_horizon: 25.0                        # s
      step_points: 3001
      omega_range: [1.0e-4, 1.0e+5]             # rad/s, Figures 5.4-5.6
    nonlinear:                                  # Figure 5.11
      initial_deg: [0.0, 0.0]
      target_deg: [30.0, 60.0]
      t_final: 25.0
      dt: 1.0e-3
      method: trapezoidal
      iteration: newton
  manip_mu:                # section 5.4.2, (5.4.5); nominal plant at delta = 0 (assumption 39)
    weights:
      W1: {given: inverse, gain: 4.0, zeros: [-0.003, -0.003], poles: [-0.6, -0.6]}
      W2: {given: inverse, gain: 100.0, zeros: [], poles: []}
      Wu: {given: inverse, gain: 0.01, zeros: [-200.0, -200.0], poles: [-2.0, -2.0]}
  manip_lpv:               # section 5.4.3 (weights as printed there)
    weights:
      W1: {given: inverse, gain: 1.25, zeros: [-0.007, -0.007], poles: [-0.7826, -0.7826]}
      W2: {given: inverse, gain: 1.0e-4, zeros: [-1.0e+7], poles: [-10.0]}
    measurement: [e, q_dot]  # controller inputs y: "12 states, 4 inputs and 2 outputs" (5.4.3) read as [e; q_dot]
                             # (docs/assumptions.md 10, 33, 35; benchmarks/bench_polytopic_readings.py)
    cover: corners         # vertices E(Pi_i)^-1 A(Pi_i) at the 8 corners of Table 5.2 (hinfgs on a descriptor psys)
    synthesis:             # options of lmicontrol.synthesis.polytopic.polytopic_hinf
      n_verify: 20         # seeded random frozen points checked on the true descriptor plant, besides the 8 vertices
      rs_bound: 1.0e+5     # trace R + trace S: y = [e; q_dot] is a singular problem (q_dot noise free), the
                           # infimum 1.8692 needs R, S -> infinity; at the default 1e7 the controllers have
                           # poles down to -6e11 and the frozen-loop norms are not computable (measured,
                           # benchmarks/polytopic_results.md); 1e5 costs 0.3 % of gamma
    frozen_points: 400     # seeded random frozen points of the true plant checked after the synthesis
    lpv_step:              # Figure 5.25: the LPV loop with p(t) on the spiral of Figure 5.24 (pdsimul)
      step_amplitude: [0.01, 0.01]   # rad
      t_final: 10.0
      dt: 1.0e-3
      method: trapezoidal
      iteration: newton
    nonlinear:             # Figure 5.26: (0, 0) to (30, 60) deg, p = p(x) measured
      initial_deg: [0.0, 0.0]
      target_deg: [30.0, 60.0]
      t_final: 10.0
      dt: 1.0e-3
      method: trapezoidal
      iteration: newton
  manip_lpv_exact:         # beyond the thesis: exact cover of E(p)^-1 = adj E / det E (16 vertices)
    plant: manip_lpv       # the generalized plant (weights, measurement) of designs/manip_lpv
    cover: exact
    exact_coordinates: tangent   # theta = (1/det H, tau, p2, p3), p1/det H = tau w(1/det H) (cases/manipulator.py)
    synthesis:
      n_verify: 20
      rs_bound: 1.0e+5
    frozen_points: 400
    nonlinear:             # the move of Figure 5.26 with this controller
      initial_deg: [0.0, 0.0]
      target_deg: [30.0, 60.0]
      t_final: 10.0
      dt: 1.0e-3
      method: trapezoidal
      iteration: newton
  rtac_hinf:               # section 6.3
    theta_deg: 45.0
    weights:
      W2: {given: inverse, gain: 0.2, zeros: [], poles: []}
      W3: {given: inverse, gain: 10.0, zeros: [-0.1], poles: [-10.0]}
    synthesis: {}
    analysis:
      omega_range: [1.0e-2, 1.0e+3]             # rad/s, Figure 6.5
      impulse_horizon: 5.0                      # s, Figure 6.6
      impulse_points: 2001
    gamma_sweep:                                # Figure 6.7: one synthesis per theta
      theta_min_deg: -84.0
      theta_max_deg: 84.0
      points: 43
  rtac_gs:                 # section 6.4
    weights:
      W3: {given: inverse, gain: 8.0, zeros: [-0.1], poles: [-10.0]}
      Wn: {given: inverse, gain: 1000.0, zeros: [], poles: []}
    synthesis:             # options of lmicontrol.synthesis.lft_gain_scheduling.LFTSynthesisOptions
                           # (measured, see benchmarks/lft_results.md, section "RTAC")
      scaling_form: thesis # (4.3.9)-(4.3.12) as printed (certificate for ||Theta|| <= 1/gamma): the
                           # unit form (whole box) is provably infeasible for Table 6.2 -- at p1 = 0.1
                           # a complex p2 = 1.13j (|theta_2| = 0.057) makes the cart mode at 11.3 rad/s
                           # uncontrollable, so no LFT certificate can cover the box
      gamma_ladder: [1.1, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0]
                           # gamma minimized (bisection, gamma_lmi = 4.45), then the controller is built
                           # at gamma_lmi * f for these factors in order and the first one that passes the
                           # frozen check (box corners + 200 random points) is kept: the certificate
                           # (||Theta|| <= 1/gamma) cannot cover the box, so the frozen check decides.
                           # Rule fixed a priori (geometric-ish ladder, not fitted to the levels that pass)
                           # (measured: 1.1, 1.25 unstable at p1 = 0.1; 1.5 -> gamma 6.68 passes)
      frequency_scale: 10.0   # s -> s/10 (cart mode 11.3 rad/s): needed for the reconstruction;
                              # without it only isolated levels (12, 35-50) pass the frozen check
    noise: both                # measurement-noise reading of the missing Figures 6.8-6.9 (docs/assumptions.md 20):
                               # both (n on theta and z), theta, z or common
    frozen_theta_deg: 45.0     # Figure 6.10: frozen operating point (theta_dot = 0); not stated in the thesis
    omega_range: [1.0e-2, 1.0e+3]
    simulations:               # Figures 6.11-6.15 (nonlinear RTAC, LFT controller scheduled by p(x))
      sin_2pi:   {disturbance: sine, amplitude: 1.0, omega: 6.283185307179586, t_final: 10.0}
      sin_12:    {disturbance: sine, amplitude: 1.0, omega: 12.0, t_final: 10.0}
      impulse:   {disturbance: impulse, amplitude: 1.0, t_final: 10.0}  # N s, applied at t = 0
    integration: {method: trapezoidal, iteration: newton, dt: 1.0e-3}
  missile_gs:              # section 7.3, (7.3.2)-(7.3.3)
    weights:
      W1: {given: direct, num: [2.01], den: [1.0, 0.201]}
      W2: {given: direct, num: [9.678, 0.029, 0.0, 0.0], den: [1.0, 1.206e+4, 1.136e+7, 1.066e+10]}
    synthesis:             # options of lmicontrol.synthesis.lft_gain_scheduling.LFTSynthesisOptions
      frequency_scale: 100.0   # time scaling s -> s/100 before the LMIs (undone on the controller);
                               # needed for conditioning: W2 spans 3e-3 to 1e4 rad/s (measured: 100-300 work)
    simulation:            # Figure 7.3: unit step of the a_zv reference along both trajectories
      reference_step: 1.0
      t_final: 2.0
      dt: 1.0e-4
      method: trapezoidal
      iteration: newton
      settling_band: 0.02  # 2 % of the step
    trajectory_1:          # section 7.3.2, smooth spiral
      Z_alpha: {offset: 2.25, amplitude: 1.70, decay: 4.0, omega: 20.0}
      M_alpha: {offset: 50.0, amplitude: 49.0, decay: 4.0, omega: 20.0}
    trajectory_2:          # not defined in the thesis: piecewise-linear path with corners (docs/assumptions.md)
      times:   [0.0, 0.15, 0.30, 0.45, 0.60, 0.75]   # s
      Z_alpha: [0.6, 3.9, 3.9, 0.6, 0.6, 2.25]
      M_alpha: [5.0, 100.0, 5.0, 5.0, 100.0, 50.0]
  missile_poly:            # polytopic counterpart of missile_gs (chapter 7 compares with its reference [3])
    plant: missile_gs      # weights, simulation settings and trajectories of designs/missile_gs
    frequency_scale: 10.0  # s -> s/10 before the LMIs, undone on the controllers; measured (gamma, fastest
                           # controller pole): 1 -> 0.2007, -9.5e4; 10 -> 0.1667, -1.3e4; 100 (missile_gs's
                           # value) -> 0.1899, -1.0e8 and unstable controller poles; 1000 -> 0.1685, -8.4e7
    synthesis:
      n_verify: 20
    frozen_points: 200     # seeded random frozen points of the box checked after the synthesis
