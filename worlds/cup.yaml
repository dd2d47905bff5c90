# The cup world: put the cup on the saucer. A world that no Python was written for: the
# person (or a script of targets, worlds/cup.targets.csv, through the replay device) moves
# the hand, the grasp assist holds the cup while both fingers touch it, and the outcome is
# the goal declared below. Lengths in metres, masses in kilograms, angles in radians; object
# placements are relative to the table-top centre. Format: docs/worlds.md.
name: cup
instruction: put the cup on the saucer
physics:
  dt: 0.008333333333333333        # 1/120 s, as the other worlds
  solver_iterations: 10
  particle_contact_threshold: 0.001

table:
  class: knowrob:Table
  size: [1.2, 0.8, 0.75]
  friction: 0.6

hand:
  start: [0.0, 0.3, 0.35]

objects:
  saucer:
    class: knowrob:Saucer
    fixed: true
    mass: 0.2
    friction: 0.8
    color: [0.92, 0.92, 0.96, 1]
    shape: {type: cylinder, radius: 0.075, length: 0.012, offset: [0, 0, 0.006]}
    placement: {x: [-0.11, -0.09], y: [-0.06, -0.04]}

  cup:
    class: knowrob:Cup
    mass: 0.15
    friction: 0.8
    color: [0.3, 0.45, 0.75, 1]
    # An open box: a thick bottom and four walls; the frame origin is the middle of its base.
    shape:
      type: compound
      parts:
        bottom: {type: box, size: [0.06, 0.06, 0.012], offset: [0, 0, 0.006]}
        wall_front: {type: box, size: [0.006, 0.06, 0.07], offset: [0.027, 0, 0.047]}
        wall_back: {type: box, size: [0.006, 0.06, 0.07], offset: [-0.027, 0, 0.047]}
        wall_left: {type: box, size: [0.048, 0.006, 0.07], offset: [0, 0.027, 0.047]}
        wall_right: {type: box, size: [0.048, 0.006, 0.07], offset: [0, -0.027, 0.047]}
    cavity: {size: [0.048, 0.048, 0.07], offset: [0, 0, 0.047]}
    grasp: [0, 0, 0.04]
    placement: {x: [0.19, 0.21], y: [-0.06, -0.04]}

assists:
  grasp: {min_grip: 0.5, release_after_steps: 6}

# Success: the cup stands upright on the saucer's top face and the hand has let go of it.
outcome:
  cup_on_saucer: {object: cup, on_top_of: saucer, upright_within_deg: 20}
