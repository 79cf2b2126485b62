$schema: "https://json-schema.org/draft/2020-12/schema"
title: lmicontrol thesis-reproduction configuration
description: >
  Structural checks of config/config.yaml.  Semantic checks that JSON schema
  cannot express (bounds ordered, weights stable and minimum-phase) are in
  lmicontrol.config.check_config.
type: object
required: [numerics, plots, manipulator, rtac, missile, designs]

$defs:
  positive: {type: number, exclusiveMinimum: 0}
  interval:
    type: array
    items: {type: number}
    minItems: 2
    maxItems: 2
  number_list:
    type: array
    items: {type: number}
  weight:
    type: object
    required: [given]
    properties:
      given: {enum: [direct, inverse]}
      gain: {type: number}
      zeros: {$ref: "#/$defs/number_list"}
      poles: {$ref: "#/$defs/number_list"}
      num: {$ref: "#/$defs/number_list", minItems: 1}
      den: {$ref: "#/$defs/number_list", minItems: 1}
    oneOf:
      - required: [gain]
      - required: [num, den]
    additionalProperties: false
  weights:
    type: object
    additionalProperties: {$ref: "#/$defs/weight"}
  manip_measurement:
    type: array
    minItems: 1
    items: {enum: [e, q, q_dot, r, u_tilde]}
  polytopic_synthesis:     # keyword options of lmicontrol.synthesis.polytopic.polytopic_hinf
    type: object
    properties:
      n_verify: {type: integer, minimum: 0}
      rs_bound: {type: number, exclusiveMinimum: 0}
      gamma_rtol: {type: number, exclusiveMinimum: 0}
      solver: {type: string}
    additionalProperties: false
  manip_run:
    type: object
    required: [initial_deg, target_deg, t_final, dt, method]
    properties:
      initial_deg: {$ref: "#/$defs/interval"}
      target_deg: {$ref: "#/$defs/interval"}
      t_final: {$ref: "#/$defs/positive"}
      dt: {$ref: "#/$defs/positive"}
      method: {enum: [trapezoidal, scipy]}
      iteration: {enum: [fixed-point, newton]}
      scipy_method: {enum: [Radau, BDF, LSODA]}
      rtol: {$ref: "#/$defs/positive"}
      atol: {$ref: "#/$defs/positive"}
    additionalProperties: false

properties:
  numerics:
    type: object
    required: [blas_threads, random_seed]
    properties:
      blas_threads: {type: integer, minimum: 1}
      random_seed: {type: integer, minimum: 0}
    additionalProperties: false
  plots:
    type: object
    required: [dpi, frequency_points]
    properties:
      dpi: {type: integer, minimum: 50, maximum: 600}
      frequency_points: {type: integer, minimum: 50}
    additionalProperties: false
  manipulator:
    type: object
    required: [parameters, lpv, determinant_plot]
    properties:
      parameters:
        type: object
        required: [m1, me, I1, Ie, l1, lc1, lce, delta_e_deg]
        properties:
          m1: {$ref: "#/$defs/positive"}
          me: {$ref: "#/$defs/positive"}
          I1: {$ref: "#/$defs/positive"}
          Ie: {$ref: "#/$defs/positive"}
          l1: {$ref: "#/$defs/positive"}
          lc1: {$ref: "#/$defs/positive"}
          lce: {$ref: "#/$defs/positive"}
          delta_e_deg: {type: number, minimum: -180, maximum: 180}
        additionalProperties: false
      lpv:
        type: object
        required: [parameter_bounds, prefilter_time_constant]
        properties:
          parameter_bounds:
            type: object
            required: [p1, p2, p3]
            additionalProperties: {$ref: "#/$defs/interval"}
          prefilter_time_constant: {$ref: "#/$defs/positive"}
          spiral: {type: object}
      determinant_plot:
        type: object
        required: [points]
        properties:
          points: {type: integer, minimum: 10}
  rtac:
    type: object
    required: [parameters, open_loop_sigma, gs_parameter_bounds]
    properties:
      parameters:
        type: object
        required: [M, m, e, I, k, epsilon]
        properties:
          M: {$ref: "#/$defs/positive"}
          m: {$ref: "#/$defs/positive"}
          e: {$ref: "#/$defs/positive"}
          I: {$ref: "#/$defs/positive"}
          k: {$ref: "#/$defs/positive"}
          epsilon: {$ref: "#/$defs/positive"}
        additionalProperties: false
      open_loop_sigma:
        type: object
        required: [theta_deg, omega_range]
        properties:
          theta_deg: {type: number}
          omega_range: {$ref: "#/$defs/interval"}
      gs_parameter_bounds:
        type: object
        required: [p1, p2]
        additionalProperties: {$ref: "#/$defs/interval"}
  missile:
    type: object
    required: [parameter_bounds]
    properties:
      parameter_bounds:
        type: object
        required: [Z_alpha, M_alpha]
        additionalProperties: {$ref: "#/$defs/interval"}
  designs:
    type: object
    properties:
      manip_lpv:
        type: object
        required: [weights, measurement, synthesis, lpv_step, nonlinear]
        properties:
          weights: {$ref: "#/$defs/weights"}
          measurement: {$ref: "#/$defs/manip_measurement"}
          cover: {enum: [corners, exact]}
          exact_coordinates: {enum: [tangent, p1, p1/det]}
          synthesis: {$ref: "#/$defs/polytopic_synthesis"}
          frozen_points: {type: integer, minimum: 0}
          lpv_step:
            type: object
            required: [step_amplitude, t_final, dt, method]
            properties:
              step_amplitude: {$ref: "#/$defs/interval"}
              t_final: {$ref: "#/$defs/positive"}
              dt: {$ref: "#/$defs/positive"}
              method: {enum: [trapezoidal, scipy]}
              iteration: {enum: [fixed-point, newton]}
            additionalProperties: false
          nonlinear:
            type: object
            required: [initial_deg, target_deg, t_final, dt, method]
            properties:
              initial_deg: {$ref: "#/$defs/interval"}
              target_deg: {$ref: "#/$defs/interval"}
              t_final: {$ref: "#/$defs/positive"}
              dt: {$ref: "#/$defs/positive"}
              method: {enum: [trapezoidal, scipy]}
              iteration: {enum: [fixed-point, newton]}
            additionalProperties: false
        additionalProperties: false
      manip_lpv_exact:
        type: object
        required: [plant, cover, synthesis]
        properties:
          plant: {type: string}
          cover: {enum: [corners, exact]}
          exact_coordinates: {enum: [tangent, p1, p1/det]}
          synthesis: {$ref: "#/$defs/polytopic_synthesis"}
          frozen_points: {type: integer, minimum: 0}
          nonlinear: {$ref: "#/$defs/manip_run"}
        additionalProperties: false
      missile_poly:
        type: object
        required: [plant, synthesis]
        properties:
          plant: {type: string}
          frequency_scale: {$ref: "#/$defs/positive"}
          synthesis: {$ref: "#/$defs/polytopic_synthesis"}
          frozen_points: {type: integer, minimum: 0}
          balance_weights: {type: boolean}
        additionalProperties: false
    additionalProperties:
      type: object
      properties:
        weights: {$ref: "#/$defs/weights"}
