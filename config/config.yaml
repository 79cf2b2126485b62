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
# Controller designs (synthesis method, weights and settings per design id).
# method selects the synthesis rule: hinf_lmi | lft | polytopic | dk
# ----------------------------------------------------------------------------
designs:
  manip_hinf:              # section 5.4.1
    method: hinf_lmi           # H-infinity by LMIs (3.5.3)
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
    method: dk                 # D-K iteration (3.6.1)
    uncertainty_weight: before_delta   # Wu before Delta (z_Delta = Wu u): same mu, better-posed first K-step (assumption 39)
    weights:
      W1: {given: inverse, gain: 4.0, zeros: [-0.003, -0.003], poles: [-0.6, -0.6]}
      W2: {given: inverse, gain: 100.0, zeros: [], poles: []}
      Wu: {given: inverse, gain: 0.01, zeros: [-200.0, -200.0], poles: [-2.0, -2.0]}
    dk:                    # D-K iteration (3.6.1); numerical choices, not in the thesis (assumption 40)
      d_order: 2           # 12 + 12 x 2 = 36 controller states (section 5.4.2)
      iterations: 20       # fixed count, best iterate kept (the iteration is not monotone)
      dscale_range: [1.0e-3, 1.0e+3]   # clip of |d_i(jw)| relative to the performance block
      kstep: auto          # SB10FD in a verified gamma bisection; the LMI kernel where a Riccati assumption fails
      kstep_time_limit: 20.0           # s per K-step
      omega: {decades: [-3.0, 3.0], points: 91}   # rad/s grid of the mu analysis and the D fit (15 per decade, assumption 40)
    analysis:              # mu analysis of the design (Figures 5.13-5.19); numbers not in the thesis are marked
      alpha_points: 12               # Figure 5.15: alpha from 0 to alpha_fraction / mu_RS (thesis: up to 1/mu_RS = 0.78)
      alpha_fraction: 0.99
      step_amplitude: [0.01, 0.01]   # rad, Figure 5.16 (as Figure 5.7; not stated for 5.16)
      step_horizon: 25.0             # s
      step_points: 2501
      q2_sweep: {start: 0.0, stop: 345.0, step: 15.0, points_per_job: 12}   # deg, Figures 5.17-5.18 (thesis grid not stated)
      q2_stability_step: 1.0         # deg: nominal stability checked for q2 = 0, 1, ..., 359
      q2_deg: [0.0, 30.0, 90.0, 180.0, 210.0]   # Figure 5.19 (not stated in the thesis; 30 and 210 are the extremes of det H)
      omega_range: [1.0e-4, 1.0e+5]  # rad/s, Figure 5.19
      mu_lmi_band: 0.02              # true repeated structure: LMI polish where the bound is within 2 % of its peak
                                     # (elsewhere the local polish; measured within 2.5e-4 of the LMI bound, assumption 45)
    nonlinear:             # Figures 5.20 and 5.28: (30, 60) to (45, 30) deg
      initial_deg: [30.0, 60.0]
      target_deg: [45.0, 30.0]
      t_final: 25.0
      dt: 1.0e-3
      method: trapezoidal
      iteration: newton
    comparison:            # Figure 5.27: the move of the H-infinity and LPV runs, (0, 0) to (30, 60) deg
      initial_deg: [0.0, 0.0]
      target_deg: [30.0, 60.0]
      t_final: 25.0
      dt: 1.0e-3
      method: trapezoidal
      iteration: newton
  manip_mu_real:           # beyond the thesis (issue 11): mu-synthesis for delta1 I2, delta2 I2 real (D-G-K, Young 1996)
    method: dgk                # plant, weights and grid of designs/manip_mu; synthesis for the true structure
    initial_controller: manip_mu   # iteration 1 = the complex D-K controller (musyn-style warm start; assumption 45)
    iteration_stride: 2        # the iteration's sweeps and fits on every 2nd point of designs/manip_mu/dk/omega
    dk:                        # the loop of the complex D-K (same K-step and time limit as designs/manip_mu/dk)
      iterations: 4            # fixed count, best iterate kept (benchmarks/mixed_mu_results.md)
      kstep: riccati
      kstep_time_limit: 20.0
    dg:                        # the D-G step (synthesis/dg_scaling.py); numerical choices, not from the thesis
      d_order: 2               # as designs/manip_mu/dk
      g_poles: 3               # poles of each fitted G-scale (6 states per real channel)
      beta_steps: 3            # K-steps of the bisection on beta per iteration
      dscale_range: [1.0e-3, 1.0e+3]
      fit: {n_starts: 3}       # random starts of each Lambda fit (DFitOptions)
      mixed: {rtol: 3.0e-3, n_random: 0, n_vertex: 0, refine_lower: false}   # the iteration's own mixed-mu sweep
    analysis: {n_random: 0, n_vertex: 0}   # the final certified mixed-mu RS / RP sweep (MixedMuOptions; full grid)
  manip_mu_r15:            # section 5.5: the mu controller reduced to 15 states (Figure 5.29)
    method: reduction
    source: manip_mu
    order: 15
    reduction: balance     # balanced truncation (thesis: "balanced model reduction via truncated and Schur methods")
    nonlinear:
      initial_deg: [30.0, 60.0]
      target_deg: [45.0, 30.0]
      t_final: 25.0
      dt: 1.0e-3
      method: trapezoidal
      iteration: newton
  manip_mu_r10:            # section 5.5: reduced to 10 states (Figure 5.30)
    method: reduction
    source: manip_mu
    order: 10
    reduction: balance
    nonlinear:
      initial_deg: [30.0, 60.0]
      target_deg: [45.0, 30.0]
      t_final: 25.0
      dt: 1.0e-3
      method: trapezoidal
      iteration: newton
  manip_lpv:               # section 5.4.3 (weights as printed there)
    method: polytopic          # polytopic gain scheduling (4.2)
    weights:
      W1: {given: inverse, gain: 1.25, zeros: [-0.007, -0.007], poles: [-0.7826, -0.7826]}
      W2: {given: inverse, gain: 1.0e-4, zeros: [-1.0e+7], poles: [-10.0]}
    # controller inputs: the thesis prints "8 vertex systems, each system having 12 states, 4 inputs and
    # 2 outputs" (5.4.3); 4 inputs = [e; q_dot] (docs/assumptions.md 10, 35; readings measured in
    # benchmarks/polytopic_results.md). Shared by manip_lpv_exact.
    measurement: [e, q_dot]
    control_weight_on: u       # W2 on the controller output u, before the pre-filter (assumption 35)
    cover: corners             # vertices E(Pi_i)^-1 A(Pi_i) at the 8 corners of Table 5.2 (assumption 33)
    synthesis:
      # y = [e; q_dot] is a singular problem (q_dot noise free): the LMI infimum is approached only as
      # trace R + trace S grows. With the kernel's bound 1e7 the controllers get poles down to -6e11 and
      # the closed-loop norms are no longer computable; 1e5 costs 0.3 % of gamma and keeps the poles
      # above the W2 pole at -1e7 (measured, benchmarks/polytopic_results.md 5.1)
      rs_bound: 1.0e+5
      verify:
        n_points: 20       # seeded random frozen points checked on the true descriptor plant, besides the 8 vertices
    checks:                # after the synthesis (results/manip_lpv/synthesis.json)
      frozen_points: 400   # seeded random frozen points of the true descriptor plant, besides the 8 corners
      quadstab: true       # (5.4.21) on the scheduled descriptor closed loop, Lyapunov-rescaled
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
      dt: 1.0e-3           # output grid
      method: scipy        # BDF with the loop's semi-analytic Jacobian: 1 s instead of 6-17 s for the
      scipy_method: BDF    # trapezoidal rule at dt = 1e-3, at the same accuracy (benchmarks/simulation_results.md)
      rtol: 1.0e-6
      atol: 1.0e-8
  manip_lpv_exact:         # beyond the thesis: the plant of manip_lpv on an exact cover of E(p)^-1 (assumption 34)
    method: polytopic
    cover: exact           # E(p)^-1 = adj E / det E: 16 vertices that contain the true plant
    exact_coordinates: tangent   # (1/det H, tau, p2, p3), t2 = tau w(t1): the tangent trapezoid (the box over
                                 # (1/det H, p1/det H) contains singular E^-1, lmicontrol.synthesis.polytopic)
    synthesis:
      rs_bound: 1.0e+5     # as manip_lpv
      verify:
        n_points: 20
    checks:
      frozen_points: 400
      quadstab: true
  rtac_hinf:               # section 6.3
    method: hinf_lmi           # H-infinity by LMIs (3.5.3)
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
      points_per_job: 11                        # scatter-gather chunks: a job's start-up (~2 s) costs more than
                                                # one synthesis (~0.5 s); 4 jobs instead of 43
  rtac_gs:                 # section 6.4
    method: lft                # LFT gain scheduling (4.3)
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
  rtac_lpv:                # beyond the thesis (issue 13): gridded LPV synthesis with parameter-dependent
                           # Lyapunov matrices (lmicontrol.synthesis.lpv_grid, lmicontrol.cases.rtac_lpv)
    plant_from: rtac_gs    # weights, noise channels, nonlinear runs and integrator of this design;
                           # box rtac/gs_parameter_bounds
    method: lpv_grid
    rate_model: identity   # identity: p1_dot = -p2 exactly (docs/assumptions.md), p2_dot unbounded;
                           # bounds: |p1_dot| <= rate_bounds/p1, |p2_dot| <= rate_bounds/p2; none: constant R, S
    include_frozen: false  # also impose the LMIs at p_dot = 0 (certifies the frozen closed loops too)
    rate_bounds: {p1: 20.0, p2: 5.0}   # |p1_dot| = |p2| <= 20 on the box
    bases:                 # monomial degrees of R(p), S(p) in the normalized parameters (tensor products)
      identity: {R: {p1: 2}, S: {}}
      bounds:   {R: {p1: 1, p2: 1}, S: {}}
      none:     {R: {}, S: {}}
    synthesis:             # options of lmicontrol.synthesis.lpv_grid.LPVGridOptions
      grid: [5, 5]         # initial design grid (points per parameter, edges included)
      max_refinements: 8
      max_added: 30        # worst failing check points added per refinement round
      frequency_scale: 10.0  # s -> s/10 (cart mode 11.3 rad/s), as for rtac_gs
      rs_bound: 3.0        # R(p_i), S <= 3 I (scaled): the smallest bound that leaves gamma within 0.1 % of the
                           # unbounded one (1e4: 2.3189, 30: 2.3189, 3: 2.3204, <= 2: no certificate; measured,
                           # benchmarks/lpv_grid_results.md); the best-conditioned certificate, hence a gentle
                           # controller (with 1e4: poles ~2e4 rad/s, the nonlinear runs fail)
      gamma_backoff: 0.01
      margin_cap: 1.0e-2
    controller:            # lmicontrol.synthesis.lpv_grid.ControllerOptions
      method: central      # analytic centres of the closed-loop LMI, tabulated and interpolated in Theta^
                           # (explicit: projection formula, high gain here since D12 = 0)
      weight: 1.0e-2       # weight of ||Theta^||_F^2 in the analytic centre
      table: [10, 9]       # initial table nodes (p1, p2); cells holding failing check points are split
      max_refinements: 3
    table:                 # the typed controller written to results/rtac_lpv/controller.npz (kind gridded): the
                           # reconstructed controller on a tensor grid (p1, p2), tensor-product cubic spline between
                           # the nodes; every interval holding a check point where the closed-loop LMI of the
                           # interpolated controller fails is halved (K(p) grows to 8e4 near p1 = 1: the nodes
                           # cluster there). Measured: 19 x 17 -> 38 x 17 (benchmarks/lpv_grid_results.md)
      sizes: [19, 17]
      max_refinements: 10
      holdout_random: 4000   # fresh seeded random points: certificate and closed-loop LMI of the typed controller
      holdout_seed: 1313
    check:                 # certificate check (numpy eigenvalues) and frozen closed-loop check
      grid: [41, 41]
      random_points: 8000
      seed: 13
      frozen_grid: [10, 9]     # includes p2 = 0 (the constant trajectories under the identity)
      frozen_random: 100
    simulation:
      lmi_stride: 10       # closed-loop LMI of the controller evaluated at every 10th sample of each run
      saturation_margin: 0.05  # outside the box the controller is scheduled by a C1 saturation of p
                               # reaching at most 5 % of the box width beyond it
    lower_bound_grid: [10, 9]    # frozen LTI optimum (hinfsyn_lmi) on this grid: the physical limit
    rate_sweep:            # figure extra_rtac_lpv_rates: gamma against nu2 (generic bounds)
      nu2: [2.0, 5.0, 20.0, 100.0]   # 100 is infeasible, hence so is every larger nu2 (the LMIs at |p2_dot| <= nu2
                                     # are implied by those at a larger bound: affine in p_dot); 200 (77 s) was dropped
      grid: [5, 5]
      max_refinements: 4
      check_grid: [21, 21]
      check_random: 500
      rs_bound: 1.0e+4     # certificate only (no controller): the bound of the issue's measurements
  missile_gs:              # section 7.3, (7.3.2)-(7.3.3)
    method: lft                # LFT gain scheduling (4.3)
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
  missile_poly:            # chapter 7's comparison: the polytopic kernel (4.2) on the plant and weights of missile_gs
    method: polytopic
    cover: corners         # the missile is affine in (Z_alpha, M_alpha), E = I: the 4 corners are exact
    synthesis:
      frequency_scale: 10.0  # s -> s/10 before the LMIs (measured: 1 -> 0.2009, 10 -> 0.1668, 100 -> 0.1899)
      verify:
        n_points: 20
    checks:
      frozen_points: 200
      quadstab: true
