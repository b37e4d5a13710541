# Household object set: everyday objects as unions of convex parts, object frame at the
# centre of the bounding box (z up when the object stands). Sizes follow MuJoCo conventions:
# sphere [r], box [half-extents], capsule [r, half-length], cylinder [r, half-height],
# ellipsoid [rx, ry, rz]; cylinders and ellipsoids become convex meshes (<= 64 vertices) at
# load time. nominal_size: largest edge of the real object's bounding box (m); mass: its
# real-world mass (kg, full containers).
name: household
description: Cans, bottles, a mug, balls, boxes, a plate, pens, an egg, tools and small precision objects.
objects:
  # --- cans -----------------------------------------------------------------------------
  - id: soda_can
    category: can
    description: 355 ml beverage can, 66 x 122 mm, full.
    nominal_size: 0.122
    mass: 0.385
    parts:
      - {kind: cylinder, size: [0.033, 0.061]}
  - id: soup_can
    category: can
    description: Condensed soup can, 67 x 101 mm, full.
    nominal_size: 0.101
    mass: 0.36
    parts:
      - {kind: cylinder, size: [0.0335, 0.0505]}
  - id: tuna_can
    category: can
    description: Flat tuna can, 85 x 39 mm, full.
    nominal_size: 0.085
    mass: 0.19
    parts:
      - {kind: cylinder, size: [0.0425, 0.0195]}

  # --- bottles (body + shoulder + neck) ---------------------------------------------------
  - id: water_bottle
    category: bottle
    description: 500 ml PET water bottle, 66 x 210 mm, full.
    nominal_size: 0.21
    mass: 0.52
    parts:
      - {kind: cylinder, size: [0.033, 0.085], pos: [0, 0, -0.02]}     # body, z -0.105..0.065
      - {kind: ellipsoid, size: [0.033, 0.033, 0.02], pos: [0, 0, 0.065]}  # shoulder dome
      - {kind: cylinder, size: [0.0135, 0.015], pos: [0, 0, 0.09]}     # neck + cap, up to 0.105
  - id: wine_bottle
    category: bottle
    description: 750 ml wine bottle, 76 x 300 mm, full.
    nominal_size: 0.30
    mass: 1.25
    parts:
      - {kind: cylinder, size: [0.038, 0.10], pos: [0, 0, -0.05]}      # body, z -0.15..0.05
      - {kind: ellipsoid, size: [0.038, 0.038, 0.04], pos: [0, 0, 0.05]}   # shoulder
      - {kind: cylinder, size: [0.0145, 0.05], pos: [0, 0, 0.10]}      # neck, up to 0.15

  # --- mug (body + handle) -----------------------------------------------------------------
  - id: mug
    category: mug
    description: Ceramic coffee mug, 80 x 95 mm body, handle on +x (18 mm finger gap).
    nominal_size: 0.11
    mass: 0.33
    parts:
      - {kind: cylinder, size: [0.04, 0.0475]}                                        # body
      - {kind: capsule, size: [0.006, 0.012], pos: [0.052, 0, 0.03], quat: [0.7071068, 0, 0.7071068, 0]}   # handle top
      - {kind: capsule, size: [0.006, 0.012], pos: [0.052, 0, -0.03], quat: [0.7071068, 0, 0.7071068, 0]}  # handle bottom
      - {kind: capsule, size: [0.006, 0.03], pos: [0.064, 0, 0]}                      # handle grip

  # --- balls ------------------------------------------------------------------------------
  - id: tennis_ball
    category: ball
    description: Tennis ball, 67 mm.
    nominal_size: 0.067
    mass: 0.058
    parts:
      - {kind: sphere, size: [0.0335]}
  - id: baseball
    category: ball
    description: Baseball, 74 mm.
    nominal_size: 0.074
    mass: 0.145
    parts:
      - {kind: sphere, size: [0.0368]}

  # --- boxes ------------------------------------------------------------------------------
  - id: juice_box
    category: box
    description: 200 ml juice carton, 40 x 63 x 105 mm.
    nominal_size: 0.105
    mass: 0.215
    parts:
      - {kind: box, size: [0.02, 0.0315, 0.0525]}
  - id: cube_5cm
    category: box
    description: Wooden toy block, 50 mm cube.
    nominal_size: 0.05
    mass: 0.09
    parts:
      - {kind: box, size: [0.025, 0.025, 0.025]}

  # --- plate ------------------------------------------------------------------------------
  - id: plate
    category: plate
    description: Side plate, 200 mm diameter, 18 mm tall (flat disc).
    nominal_size: 0.20
    mass: 0.35
    parts:
      - {kind: cylinder, size: [0.10, 0.009]}

  # --- pens -------------------------------------------------------------------------------
  - id: pen
    category: pen
    description: Ballpoint pen, 9 x 141 mm.
    nominal_size: 0.141
    mass: 0.011
    parts:
      - {kind: capsule, size: [0.0045, 0.066]}
  - id: marker
    category: pen
    description: Whiteboard marker, 19 x 125 mm.
    nominal_size: 0.125
    mass: 0.017
    parts:
      - {kind: cylinder, size: [0.0095, 0.0625]}

  # --- egg --------------------------------------------------------------------------------
  - id: egg
    category: egg
    description: Large hen's egg, 43 x 57 mm.
    nominal_size: 0.057
    mass: 0.06
    parts:
      - {kind: ellipsoid, size: [0.0215, 0.0215, 0.0285]}

  # --- tools (handle + shaft) -------------------------------------------------------------
  - id: screwdriver
    category: tool
    description: Screwdriver, 29 mm handle, 6 mm shaft, 200 mm long.
    nominal_size: 0.20
    mass: 0.075
    parts:
      - {kind: cylinder, size: [0.0145, 0.05], pos: [0, 0, -0.05]}     # handle, z -0.10..0
      - {kind: capsule, size: [0.003, 0.0485], pos: [0, 0, 0.0485]}    # shaft, tip at z 0.10
  - id: wooden_spoon
    category: tool
    description: Wooden spoon, 10 mm handle, 44 x 70 mm bowl, 265 mm long.
    nominal_size: 0.265
    mass: 0.03
    parts:
      - {kind: capsule, size: [0.005, 0.10], pos: [0, 0, -0.03]}       # handle, z -0.135..0.075
      - {kind: ellipsoid, size: [0.022, 0.006, 0.035], pos: [0, 0, 0.095]}  # bowl, up to 0.13

  # --- small precision objects ------------------------------------------------------------
  - id: marble
    category: small
    description: Glass marble, 16 mm.
    nominal_size: 0.016
    mass: 0.0054
    parts:
      - {kind: sphere, size: [0.008]}
  - id: coin
    category: small
    description: Coin, 24 mm diameter, 2 mm thick.
    nominal_size: 0.024
    mass: 0.0075
    parts:
      - {kind: cylinder, size: [0.012, 0.001]}
  - id: cube_2cm
    category: small
    description: Wooden cube, 20 mm.
    nominal_size: 0.02
    mass: 0.006
    parts:
      - {kind: box, size: [0.01, 0.01, 0.01]}
