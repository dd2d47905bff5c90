# The pizza world: pour tomato sauce from the cup onto the flattened dough, spread it with the
# spoon, scoop cheese and champignons from their bowls and scatter them over the pizza.
# Lengths in metres, masses in kilograms, angles in radians; object placements are relative
# to the table-top centre. Format: docs/worlds.md.
name: pizza
instruction: make a pizza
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
  pizza_dough:
    class: knowrob:Pizza
    fixed: true
    mass: 0.4
    friction: 1.2
    color: [0.93, 0.82, 0.6, 1]
    # A disc with a raised crust (twelve boxes round its edge) that keeps sauce in unless it is
    # pushed or poured over it. The first part (the disc) is what "on the dough" is measured on.
    shape:
      type: compound
      parts:
        disc: {type: cylinder, radius: 0.15, length: 0.012, offset: [0, 0, 0.006]}
        crust_00: {type: box, size: [0.022, 0.082, 0.012], offset: [0.1400, 0.0000, 0.018], rpy: [0, 0, 0.0000]}
        crust_01: {type: box, size: [0.022, 0.082, 0.012], offset: [0.1212, 0.0700, 0.018], rpy: [0, 0, 0.5236]}
        crust_02: {type: box, size: [0.022, 0.082, 0.012], offset: [0.0700, 0.1212, 0.018], rpy: [0, 0, 1.0472]}
        crust_03: {type: box, size: [0.022, 0.082, 0.012], offset: [0.0000, 0.1400, 0.018], rpy: [0, 0, 1.5708]}
        crust_04: {type: box, size: [0.022, 0.082, 0.012], offset: [-0.0700, 0.1212, 0.018], rpy: [0, 0, 2.0944]}
        crust_05: {type: box, size: [0.022, 0.082, 0.012], offset: [-0.1212, 0.0700, 0.018], rpy: [0, 0, 2.6180]}
        crust_06: {type: box, size: [0.022, 0.082, 0.012], offset: [-0.1400, 0.0000, 0.018], rpy: [0, 0, 3.1416]}
        crust_07: {type: box, size: [0.022, 0.082, 0.012], offset: [-0.1212, -0.0700, 0.018], rpy: [0, 0, 3.6652]}
        crust_08: {type: box, size: [0.022, 0.082, 0.012], offset: [-0.0700, -0.1212, 0.018], rpy: [0, 0, 4.1888]}
        crust_09: {type: box, size: [0.022, 0.082, 0.012], offset: [-0.0000, -0.1400, 0.018], rpy: [0, 0, 4.7124]}
        crust_10: {type: box, size: [0.022, 0.082, 0.012], offset: [0.0700, -0.1212, 0.018], rpy: [0, 0, 5.2360]}
        crust_11: {type: box, size: [0.022, 0.082, 0.012], offset: [0.1212, -0.0700, 0.018], rpy: [0, 0, 5.7596]}
    placement: {x: [-0.08, 0.0], y: [-0.06, 0.04]}

  sauce_cup:
    class: knowrob:Cup
    mass: 0.12
    friction: 0.3
    color: [0.9, 0.9, 0.95, 0.6]
    # An open box: a thick bottom (thin ones let piled particles through) and four walls.
    shape:
      type: compound
      parts:
        bottom: {type: box, size: [0.07, 0.07, 0.014], offset: [0, 0, 0.007]}
        wall_front: {type: box, size: [0.006, 0.07, 0.08], offset: [0.032, 0, 0.046]}
        wall_back: {type: box, size: [0.006, 0.07, 0.08], offset: [-0.032, 0, 0.046]}
        wall_left: {type: box, size: [0.058, 0.006, 0.08], offset: [0, 0.032, 0.046]}
        wall_right: {type: box, size: [0.058, 0.006, 0.08], offset: [0, -0.032, 0.046]}
    cavity: {size: [0.058, 0.058, 0.072], offset: [0, 0, 0.05]}
    opening: [0, 0, 0.086]
    grasp: [0, 0, 0.045]
    placement: {x: [0.26, 0.34], y: [-0.28, -0.2]}

  cheese_bowl:
    class: knowrob:Bowl
    fixed: true
    mass: 0.3
    friction: 0.3
    color: [0.85, 0.85, 0.8, 1]
    shape:
      type: compound
      parts:
        bottom: {type: box, size: [0.13, 0.13, 0.006], offset: [0, 0, 0.003]}
        wall_front: {type: box, size: [0.006, 0.13, 0.022], offset: [0.062, 0, 0.017]}
        wall_back: {type: box, size: [0.006, 0.13, 0.022], offset: [-0.062, 0, 0.017]}
        wall_left: {type: box, size: [0.118, 0.006, 0.022], offset: [0, 0.062, 0.017]}
        wall_right: {type: box, size: [0.118, 0.006, 0.022], offset: [0, -0.062, 0.017]}
    cavity: {size: [0.118, 0.118, 0.022], offset: [0, 0, 0.017]}
    placement: {x: [0.26, 0.32], y: [0.0, 0.06]}

  champignon_bowl:
    class: knowrob:Bowl
    fixed: true
    mass: 0.3
    friction: 0.3
    color: [0.8, 0.75, 0.7, 1]
    shape:
      type: compound
      parts:
        bottom: {type: box, size: [0.13, 0.13, 0.006], offset: [0, 0, 0.003]}
        wall_front: {type: box, size: [0.006, 0.13, 0.022], offset: [0.062, 0, 0.017]}
        wall_back: {type: box, size: [0.006, 0.13, 0.022], offset: [-0.062, 0, 0.017]}
        wall_left: {type: box, size: [0.118, 0.006, 0.022], offset: [0, 0.062, 0.017]}
        wall_right: {type: box, size: [0.118, 0.006, 0.022], offset: [0, -0.062, 0.017]}
    cavity: {size: [0.118, 0.118, 0.022], offset: [0, 0, 0.017]}
    placement: {x: [0.26, 0.32], y: [0.2, 0.26]}

  spoon:
    class: knowrob:Spoon
    mass: 0.06
    friction: 0.4
    color: [0.7, 0.7, 0.75, 1]
    # Frame origin at the back edge of the head, which points along +x; a neck raises the
    # handle 3 cm above the head (a flat spoon could not reach into a bowl past its wall).
    shape:
      type: compound
      parts:
        head: {type: box, size: [0.07, 0.05, 0.004], offset: [0.035, 0, 0.002]}
        neck: {type: box, size: [0.05, 0.012, 0.008], offset: [-0.022, 0, 0.017], rpy: [0, 0.7, 0]}
        handle: {type: box, size: [0.13, 0.02, 0.012], offset: [-0.105, 0, 0.036]}
    grasp: [-0.11, 0, 0.036]
    placement: {x: [-0.34, -0.28], y: [0.22, 0.28], yaw: [-0.3, 0.3]}

particles:
  sauce:
    class: knowrob:Sauce
    count: 140
    radius: 0.006
    mass: 0.0006
    friction: 0.9
    rolling_friction: 0.2
    color: [0.8, 0.1, 0.05, 1]
    container: sauce_cup
  cheese:
    class: knowrob:Cheese
    count: 30
    radius: 0.006
    mass: 0.0008
    friction: 0.9
    rolling_friction: 0.02
    color: [1.0, 0.95, 0.6, 1]
    container: cheese_bowl
  champignon:
    class: knowrob:Champignon
    count: 20
    radius: 0.008
    mass: 0.001
    friction: 0.9
    rolling_friction: 0.02
    color: [0.6, 0.5, 0.4, 1]
    container: champignon_bowl

assists:
  grasp: {min_grip: 0.5, release_after_steps: 6}
  flow:
    - {group: sauce, surface: pizza_dough, check_every_steps: 2}
  spoon:
    tool: spoon
    tool_part: head
    groups: [cheese, champignon]
    check_every_steps: 4
    release_tilt_deg: 35
    max_particles: 40
