# The pancake world: pour batter from the bottle onto the pancake maker, let it set, flip it
# with the spatula. Lengths in metres, masses in kilograms, angles in radians; object
# placements are relative to the table-top centre. Format: docs/worlds.md.
name: pancake
instruction: make a pancake
physics:
  dt: 0.008333333333333333        # 1/120 s (see docs/performance.md)
  solver_iterations: 10
  particle_contact_threshold: 0.001

table:
  class: knowrob:Table
  size: [1.2, 0.8, 0.75]
  friction: 0.6

hand:
  start: [0.0, 0.3, 0.35]

objects:
  pancake_maker:
    class: knowrob:PancakeMaker
    fixed: true
    mass: 3.0
    friction: 1.5
    color: [0.25, 0.25, 0.25, 1]
    shape: {type: cylinder, radius: 0.13, length: 0.04, offset: [0, 0, 0.02]}
    placement: {x: [-0.06, 0.02], y: [-0.05, 0.05]}

  batter_bottle:
    class: knowrob:Mondamin
    mass: 0.15
    friction: 0.3
    color: [0.95, 0.9, 0.75, 0.6]
    # A closed hollow box: a thick bottom (thin ones let piled particles through), four walls
    # and a top. The batter leaves through the opening at the top's -y edge, where it runs
    # when the wrist turns the bottle about x, metered by the pour assist (assists.pour).
    shape:
      type: compound
      parts:
        bottom: {type: box, size: [0.07, 0.07, 0.014], offset: [0, 0, 0.007]}
        wall_front: {type: box, size: [0.006, 0.07, 0.17], offset: [0.032, 0, 0.091]}
        wall_back: {type: box, size: [0.006, 0.07, 0.17], offset: [-0.032, 0, 0.091]}
        wall_left: {type: box, size: [0.058, 0.006, 0.17], offset: [0, 0.032, 0.091]}
        wall_right: {type: box, size: [0.058, 0.006, 0.17], offset: [0, -0.032, 0.091]}
        top: {type: box, size: [0.07, 0.07, 0.006], offset: [0, 0, 0.179]}
    cavity: {size: [0.058, 0.058, 0.162], offset: [0, 0, 0.095]}
    opening: [0, -0.025, 0.182]
    grasp: [0, 0, 0.09]
    placement: {x: [0.24, 0.34], y: [-0.26, -0.16]}

  spatula:
    class: knowrob:Spatula
    mass: 0.12
    friction: 0.15
    color: [0.6, 0.6, 0.65, 1]
    # Frame origin where the blade meets the handle; the blade points along +x.
    shape:
      type: compound
      parts:
        handle: {type: box, size: [0.15, 0.025, 0.02], offset: [-0.075, 0, 0.01]}
        blade: {type: box, size: [0.11, 0.1, 0.003], offset: [0.055, 0, 0.0015]}
    grasp: [-0.1, 0, 0.01]
    placement: {x: [-0.3, -0.22], y: [0.2, 0.28], yaw: [-0.3, 0.3]}

particles:
  batter:
    class: knowrob:LiquidTangibleThing
    count: 250
    radius: 0.005
    mass: 0.0008
    friction: 0.8
    rolling_friction: 0.01
    color: [0.95, 0.85, 0.5, 1]
    container: batter_bottle

assists:
  grasp: {min_grip: 0.5, release_after_steps: 6}
  flow:
    - {group: batter, surface: pancake_maker, check_every_steps: 2}
  # The batter runs out as a stream of at most 250 particles/s once the bottle tilts past 80
  # degrees, all of it by 135 degrees (particles would otherwise all leave at once).
  pour:
    - {group: batter, flow_rate: 250, start_tilt_deg: 80, full_tilt_deg: 135}
  pancake:
    group: batter
    surface: pancake_maker
    tool: spatula
    tool_part: blade
    check_every_steps: 12
    settle_speed: 0.05
    settle_time: 0.8
    min_particles: 30
    carry_max_tilt_deg: 60
