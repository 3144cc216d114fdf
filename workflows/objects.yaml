# Object database (DESIGN.md §4.4; thesis §5.1.2). Schema: schemas/objects.schema.json.
# Object frame at the bottom centre, z up; metres, kilograms, radians; poses [x, y, z, rx, ry, rz].
# Sizes follow the real products of the KIT Object Models the thesis uses (measured from
# typical packages: a 0.5 l and a 1.5 l PET bottle, a 0.7 l glass water bottle, ...).
format: pbd.objects/1
description: Everyday objects of the thesis experiments (§5.2-§5.5), built from primitives.
objects:
  # --- bottles (grasping §5.2.1, bottle in crate/fridge §5.4, opening/closing §5.3.1, §5.5.1) ---
  coke_plastic_small:
    description: 0.5 l PET bottle (KIT CokePlasticSmall) with a screw cap on a revolute joint.
    category: bottle
    symmetry_axis: [0, 0, 1]  # a body of revolution about z (the cap too)
    mass: 0.55
    color: [0.55, 0.12, 0.1, 1.0]
    geometry:
      - union:
          - {cylinder: {radius: 0.033, height: 0.131}, pose: [0, 0, 0.0655, 0, 0, 0]}
          - {frustum: {bottom_radius: 0.033, top_radius: 0.0125, height: 0.05}, pose: [0, 0, 0.155, 0, 0, 0]}
          - {cylinder: {radius: 0.0125, height: 0.021}, pose: [0, 0, 0.1895, 0, 0, 0]}
    links:
      cap:
        mass: 0.003
        color: [0.9, 0.1, 0.1, 1.0]
        geometry:
          - {cylinder: {radius: 0.015, height: 0.018}, pose: [0, 0, 0.209, 0, 0, 0]}
    joints:
      cap: {type: revolute, parent: base, child: cap, axis: [0, 0, 1], origin: [0, 0, 0.2, 0, 0, 0], limits: [-12.566, 12.566], friction: 0.02}
    frames:
      opening: {pose: [0, 0, 0.2, 0, 0, 0], description: 'top of the neck, under the cap'}
      cap: {pose: [0, 0, 0.209, 0, 0, 0], link: cap, description: centre of mass of the cap}
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.09, 0, 0, 0]
  sprudelflasche:
    description: 0.7 l glass mineral-water bottle (KIT Sprudelflasche), the medium bottle.
    category: bottle
    symmetry_axis: [0, 0, 1]  # a body of revolution about z (the cap too)
    mass: 1.15
    color: [0.3, 0.6, 0.35, 0.9]
    geometry:
      - union:
          - {cylinder: {radius: 0.037, height: 0.161}, pose: [0, 0, 0.0805, 0, 0, 0]}
          - {frustum: {bottom_radius: 0.037, top_radius: 0.014, height: 0.07}, pose: [0, 0, 0.195, 0, 0, 0]}
          - {cylinder: {radius: 0.014, height: 0.031}, pose: [0, 0, 0.2445, 0, 0, 0]}
    links:
      cap:
        mass: 0.004
        color: [0.85, 0.85, 0.2, 1.0]
        geometry:
          - {cylinder: {radius: 0.016, height: 0.018}, pose: [0, 0, 0.269, 0, 0, 0]}
    joints:
      cap: {type: revolute, parent: base, child: cap, axis: [0, 0, 1], origin: [0, 0, 0.26, 0, 0, 0], limits: [-12.566, 12.566], friction: 0.02}
    frames:
      opening: [0, 0, 0.26, 0, 0, 0]
      cap: {pose: [0, 0, 0.269, 0, 0, 0], link: cap}
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.11, 0, 0, 0]
  coke_plastic_large:
    description: 1.5 l PET bottle (KIT CokePlasticLarge); the bottle of the dynamics experiment §5.5.1.
    category: bottle
    symmetry_axis: [0, 0, 1]  # a body of revolution about z (the cap too)
    mass: 1.6
    color: [0.45, 0.1, 0.08, 1.0]
    geometry:
      - union:
          - {cylinder: {radius: 0.046, height: 0.211}, pose: [0, 0, 0.1055, 0, 0, 0]}
          - {frustum: {bottom_radius: 0.046, top_radius: 0.0125, height: 0.07}, pose: [0, 0, 0.245, 0, 0, 0]}
          - {cylinder: {radius: 0.0125, height: 0.021}, pose: [0, 0, 0.2895, 0, 0, 0]}
    links:
      cap:
        mass: 0.003
        color: [0.9, 0.1, 0.1, 1.0]
        geometry:
          - {cylinder: {radius: 0.015, height: 0.018}, pose: [0, 0, 0.309, 0, 0, 0]}
    joints:
      cap: {type: revolute, parent: base, child: cap, axis: [0, 0, 1], origin: [0, 0, 0.3, 0, 0, 0], limits: [-12.566, 12.566], friction: 0.02}
    frames:
      opening: [0, 0, 0.3, 0, 0, 0]
      cap: {pose: [0, 0, 0.309, 0, 0, 0], link: cap}
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.13, 0, 0, 0]

  # --- grasping objects of §5.2.1 (Tables 5.1-5.4) ---
  pringles:
    description: Pringles chips can, 75 mm x 235 mm with a lid rim (KIT Pringles).
    category: can
    symmetry_axis: [0, 0, 1]
    mass: 0.2
    color: [0.8, 0.15, 0.1, 1.0]
    geometry:
      - union:
          - {cylinder: {radius: 0.0375, height: 0.23}, pose: [0, 0, 0.115, 0, 0, 0]}
          - {cylinder: {radius: 0.039, height: 0.006}, pose: [0, 0, 0.232, 0, 0, 0]}
    frames:
      top: [0, 0, 0.235, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.115, 0, 0, 0]
  danish_ham:
    description: Rectangular ham tin with a rim (KIT DanishHam).
    category: box
    mass: 0.455
    color: [0.75, 0.7, 0.3, 1.0]
    geometry:
      - {box: {size: [0.125, 0.085, 0.064]}, pose: [0, 0, 0.032, 0, 0, 0]}
      - {box: {size: [0.131, 0.091, 0.006]}, pose: [0, 0, 0.061, 0, 0, 0]}
    frames:
      top: [0, 0, 0.064, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.032, 0, 0, 0]
      front: [0.0625, 0, 0.032, 0, 1.5708, 0]
  orange_marmelade:
    description: Marmalade jar with a screw lid (KIT OrangeMarmelade).
    category: jar
    mass: 0.45
    color: [0.95, 0.55, 0.1, 1.0]
    geometry:
      - {cylinder: {radius: 0.034, height: 0.091}, pose: [0, 0, 0.0455, 0, 0, 0]}
      - {cylinder: {radius: 0.036, height: 0.016}, pose: [0, 0, 0.098, 0, 0, 0], color: [0.9, 0.9, 0.9, 1.0]}
    frames:
      top: [0, 0, 0.106, 0, 0, 0]
      lid: [0, 0, 0.098, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.05, 0, 0, 0]
  vitalis_cereals:
    description: Vitalis muesli box, 600 g (KIT VitalisCereals).
    category: box
    mass: 0.6
    color: [0.2, 0.45, 0.8, 1.0]
    geometry:
      - {box: {size: [0.19, 0.075, 0.28]}, pose: [0, 0, 0.14, 0, 0, 0]}
    frames:
      top: [0, 0, 0.28, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.14, 0, 0, 0]
      front: [0, -0.0375, 0.14, 1.5708, 0, 0]
  smacks:
    description: Smacks cereal box (KIT Smacks).
    category: box
    mass: 0.4
    color: [0.95, 0.8, 0.15, 1.0]
    geometry:
      - {box: {size: [0.2, 0.07, 0.3]}, pose: [0, 0, 0.15, 0, 0, 0]}
    frames:
      top: [0, 0, 0.3, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.15, 0, 0, 0]
      front: [0, -0.035, 0.15, 1.5708, 0, 0]
  yellow_salt_box:
    description: Yellow salt box, 500 g (KIT YellowSaltCube / YellowSaltBox).
    category: box
    mass: 0.5
    color: [0.98, 0.9, 0.1, 1.0]
    geometry:
      - {box: {size: [0.085, 0.055, 0.13]}, pose: [0, 0, 0.065, 0, 0, 0]}
    frames:
      top: [0, 0, 0.13, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.065, 0, 0, 0]
  mildessa:
    description: Mildessa sauerkraut tin, 850 ml (Tables 5.1-5.4).
    category: can
    mass: 0.85
    color: [0.3, 0.65, 0.3, 1.0]
    geometry:
      - union:
          - {cylinder: {radius: 0.05, height: 0.115}, pose: [0, 0, 0.0575, 0, 0, 0]}
          - {cylinder: {radius: 0.0515, height: 0.006}, pose: [0, 0, 0.112, 0, 0, 0]}
          - {cylinder: {radius: 0.0515, height: 0.006}, pose: [0, 0, 0.003, 0, 0, 0]}
    frames:
      top: [0, 0, 0.115, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.0575, 0, 0, 0]
  becher:
    description: Plastic beaker without handle (Becher, Table 5.3); also a pour-in cup.
    category: cup
    symmetry_axis: [0, 0, 1]
    mass: 0.05
    color: [0.95, 0.95, 0.95, 1.0]
    geometry:
      - difference:
          - {frustum: {bottom_radius: 0.03, top_radius: 0.037, height: 0.1}, pose: [0, 0, 0.05, 0, 0, 0]}
          - {frustum: {bottom_radius: 0.027, top_radius: 0.0345, height: 0.1}, pose: [0, 0, 0.053, 0, 0, 0]}
        collision:
          - {cylinder: {radius: 0.03, height: 0.003}, pose: [0, 0, 0.0015, 0, 0, 0]}
          - {ring: {outer_radius: [0.03021, 0.037], inner_radius: [0.027, 0.034275], height: 0.097}, pose: [0, 0, 0.0515, 0, 0, 0]}
    frames:
      opening: [0, 0, 0.1, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.04, 0, 0, 0]

  # --- cups, saucer, plates (pour-in §5.2.2, cup on saucer §5.3.2) ---
  cup:
    description: Coffee cup with handle, the pour-in cup.
    category: cup
    mass: 0.25
    color: [0.95, 0.95, 0.9, 1.0]
    geometry:
      - difference:
          - union:
              - {cylinder: {radius: 0.04, height: 0.075}, pose: [0, 0, 0.0375, 0, 0, 0]}
              - {torus: {major_radius: 0.02, minor_radius: 0.005}, pose: [0.055, 0, 0.04, 1.5708, 0, 0]}
          - {cylinder: {radius: 0.036, height: 0.075}, pose: [0, 0, 0.0435, 0, 0, 0]}
        collision:
          - {cylinder: {radius: 0.04, height: 0.006}, pose: [0, 0, 0.003, 0, 0, 0]}
          - {ring: {outer_radius: 0.04, inner_radius: 0.036, height: 0.069}, pose: [0, 0, 0.0405, 0, 0, 0]}
          - {ring: {outer_radius: 0.025, inner_radius: 0.015, height: 0.01, segments: 24, angles: [-2.4, 2.4]}, pose: [0.055, 0, 0.04, 1.5708, 0, 0]}
    frames:
      opening: [0, 0, 0.075, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.03, 0, 0, 0]
      handle: [0.075, 0, 0.04, 0, 0, 0]
  mug:
    description: Tall mug with handle.
    category: cup
    mass: 0.35
    color: [0.2, 0.4, 0.75, 1.0]
    geometry:
      - difference:
          - union:
              - {cylinder: {radius: 0.042, height: 0.095}, pose: [0, 0, 0.0475, 0, 0, 0]}
              - {torus: {major_radius: 0.025, minor_radius: 0.006}, pose: [0.06, 0, 0.05, 1.5708, 0, 0]}
          - {cylinder: {radius: 0.038, height: 0.095}, pose: [0, 0, 0.0545, 0, 0, 0]}
        collision:
          - {cylinder: {radius: 0.042, height: 0.007}, pose: [0, 0, 0.0035, 0, 0, 0]}
          - {ring: {outer_radius: 0.042, inner_radius: 0.038, height: 0.088}, pose: [0, 0, 0.051, 0, 0, 0]}
          - {ring: {outer_radius: 0.031, inner_radius: 0.019, height: 0.012, segments: 24, angles: [-2.3, 2.3]}, pose: [0.06, 0, 0.05, 1.5708, 0, 0]}
    frames:
      opening: [0, 0, 0.095, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.04, 0, 0, 0]
      handle: [0.085, 0, 0.05, 0, 0, 0]
  glass:
    description: Drinking glass.
    category: cup
    symmetry_axis: [0, 0, 1]
    mass: 0.2
    color: [0.75, 0.85, 0.95, 0.6]
    geometry:
      - difference:
          - {cylinder: {radius: 0.032, height: 0.12}, pose: [0, 0, 0.06, 0, 0, 0]}
          - {cylinder: {radius: 0.029, height: 0.12}, pose: [0, 0, 0.068, 0, 0, 0]}
        collision:
          - {cylinder: {radius: 0.032, height: 0.008}, pose: [0, 0, 0.004, 0, 0, 0]}
          - {ring: {outer_radius: 0.032, inner_radius: 0.029, height: 0.112}, pose: [0, 0, 0.064, 0, 0, 0]}
    frames:
      opening: [0, 0, 0.12, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.05, 0, 0, 0]
  measuring_cup:
    description: 1 l measuring cup with handle, the second pour-in vessel of the robot tests (§5.3.2).
    category: cup
    mass: 0.2
    color: [0.85, 0.9, 0.95, 0.8]
    geometry:
      - difference:
          - union:
              - {cylinder: {radius: 0.06, height: 0.14}, pose: [0, 0, 0.07, 0, 0, 0]}
              - {torus: {major_radius: 0.035, minor_radius: 0.007}, pose: [0.08, 0, 0.08, 1.5708, 0, 0]}
          - {cylinder: {radius: 0.057, height: 0.14}, pose: [0, 0, 0.074, 0, 0, 0]}
        collision:
          - {cylinder: {radius: 0.06, height: 0.004}, pose: [0, 0, 0.002, 0, 0, 0]}
          - {ring: {outer_radius: 0.06, inner_radius: 0.057, height: 0.136}, pose: [0, 0, 0.072, 0, 0, 0]}
          - {ring: {outer_radius: 0.042, inner_radius: 0.028, height: 0.014, segments: 24, angles: [-2.1, 2.1]}, pose: [0.08, 0, 0.08, 1.5708, 0, 0]}
    frames:
      opening: [0, 0, 0.14, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.05, 0, 0, 0]
      handle: [0.11, 0, 0.08, 0, 0, 0]
  saucer:
    description: Saucer with a recess for the cup.
    category: plate
    mass: 0.2
    color: [0.95, 0.95, 0.9, 1.0]
    geometry:
      - difference:
          - {cylinder: {radius: 0.075, height: 0.012}, pose: [0, 0, 0.006, 0, 0, 0]}
          - {cylinder: {radius: 0.035, height: 0.006}, pose: [0, 0, 0.012, 0, 0, 0]}
        collision:
          - {cylinder: {radius: 0.075, height: 0.009}, pose: [0, 0, 0.0045, 0, 0, 0]}
          - {ring: {outer_radius: 0.075, inner_radius: 0.035, height: 0.003}, pose: [0, 0, 0.0105, 0, 0, 0]}
    frames:
      center: {pose: [0, 0, 0.009, 0, 0, 0], extent: [0.07, 0.07], description: bottom of the recess}
      bottom: [0, 0, 0, 0, 0, 0]
  plate_small:
    description: Dessert plate.
    category: plate
    mass: 0.35
    color: [0.95, 0.95, 0.95, 1.0]
    geometry:
      - difference:
          - {cylinder: {radius: 0.1, height: 0.015}, pose: [0, 0, 0.0075, 0, 0, 0]}
          - {cylinder: {radius: 0.075, height: 0.016}, pose: [0, 0, 0.015, 0, 0, 0]}
        collision:
          - {cylinder: {radius: 0.1, height: 0.007}, pose: [0, 0, 0.0035, 0, 0, 0]}
          - {ring: {outer_radius: 0.1, inner_radius: 0.075, height: 0.008}, pose: [0, 0, 0.011, 0, 0, 0]}
    frames:
      center: {pose: [0, 0, 0.007, 0, 0, 0], extent: [0.15, 0.15]}
      bottom: [0, 0, 0, 0, 0, 0]
  plate_large:
    description: Dinner plate.
    category: plate
    mass: 0.6
    color: [0.95, 0.95, 0.95, 1.0]
    geometry:
      - difference:
          - {cylinder: {radius: 0.13, height: 0.02}, pose: [0, 0, 0.01, 0, 0, 0]}
          - {cylinder: {radius: 0.1, height: 0.02}, pose: [0, 0, 0.02, 0, 0, 0]}
        collision:
          - {cylinder: {radius: 0.13, height: 0.01}, pose: [0, 0, 0.005, 0, 0, 0]}
          - {ring: {outer_radius: 0.13, inner_radius: 0.1, height: 0.01}, pose: [0, 0, 0.015, 0, 0, 0]}
    frames:
      center: {pose: [0, 0, 0.01, 0, 0, 0], extent: [0.2, 0.2]}
      bottom: [0, 0, 0, 0, 0, 0]

  # --- task A: cylinder / bottle in crate (§5.4.1) ---
  cylinder:
    description: Wooden cylinder of task A.
    category: cylinder
    symmetry_axis: [0, 0, 1]
    mass: 0.3
    color: [0.8, 0.6, 0.35, 1.0]
    geometry:
      - {cylinder: {radius: 0.03, height: 0.18}, pose: [0, 0, 0.09, 0, 0, 0]}
    frames:
      top: [0, 0, 0.18, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.09, 0, 0, 0]
  crate:
    description: Bottle crate with 2 x 3 pockets of 0.10 m (rows along y, columns along x).
    category: container
    mass: 1.6
    color: [0.15, 0.35, 0.7, 1.0]
    geometry:
      - difference:
          - {box: {size: [0.332, 0.224, 0.26]}, pose: [0, 0, 0.13, 0, 0, 0]}
          - grid:
              rows: 2
              cols: 3
              step: [0.108, 0.108]
              part: {box: {size: [0.1, 0.1, 0.26]}}
            pose: [0, 0, 0.141, 0, 0, 0]
        # Bottom, outer walls and pocket dividers (walls 8 mm, pocket floor at 11 mm).
        collision:
          - {box: {size: [0.332, 0.224, 0.011]}, pose: [0, 0, 0.0055, 0, 0, 0]}
          - grid: {rows: 3, cols: 1, step: [0, 0.108], part: {box: {size: [0.332, 0.008, 0.249]}}}
            pose: [0, 0, 0.1355, 0, 0, 0]
          - grid: {rows: 1, cols: 4, step: [0.108, 0], part: {box: {size: [0.008, 0.224, 0.249]}}}
            pose: [0, 0, 0.1355, 0, 0, 0]
    frames:
      top: [0, 0, 0.26, 0, 0, 0]
      center: [0, 0, 0.13, 0, 0, 0]
    frame_grids:
      - {prefix: pocket_, names: [1, 2, 3, 4, 5, 6], rows: 2, cols: 3, step: [0.108, 0.108], origin: [0, 0, 0.011, 0, 0, 0], extent: [0.1, 0.1]}

  # --- task B: fridge with door (§5.4.2, §4.5 example) ---
  fridge:
    description: Fridge (0.6 x 0.6 x 1.45 m), front towards +x, door hinged on the -y side, three door bins.
    category: furniture
    mass: 45.0
    color: [0.92, 0.92, 0.92, 1.0]
    geometry:
      - difference:
          - {box: {size: [0.6, 0.6, 1.45]}, pose: [0, 0, 0.725, 0, 0, 0]}
          - {box: {size: [0.57, 0.54, 1.3]}, pose: [0.04, 0, 0.75, 0, 0, 0]}
        # Back, side, bottom and top panels; the front is open.
        collision:
          - {box: {size: [0.055, 0.6, 1.45]}, pose: [-0.2725, 0, 0.725, 0, 0, 0]}
          - grid: {rows: 2, cols: 1, step: [0, 0.57], part: {box: {size: [0.6, 0.03, 1.45]}}}
            pose: [0, 0, 0.725, 0, 0, 0]
          - {box: {size: [0.6, 0.6, 0.1]}, pose: [0, 0, 0.05, 0, 0, 0]}
          - {box: {size: [0.6, 0.6, 0.05]}, pose: [0, 0, 1.425, 0, 0, 0]}
      - {box: {size: [0.42, 0.54, 0.01]}, pose: [-0.06, 0, 0.55, 0, 0, 0], color: [0.8, 0.9, 0.95, 1.0]}
      - {box: {size: [0.42, 0.54, 0.01]}, pose: [-0.06, 0, 1.0, 0, 0, 0], color: [0.8, 0.9, 0.95, 1.0]}
    links:
      door:
        mass: 6.0
        geometry:
          - {box: {size: [0.04, 0.6, 1.4]}, pose: [0.32, 0, 0.75, 0, 0, 0]}
          - {box: {size: [0.03, 0.03, 0.3]}, pose: [0.355, 0.25, 0.9, 0, 0, 0], color: [0.5, 0.5, 0.5, 1.0]}
          - difference:
              - {box: {size: [0.09, 0.5, 0.08]}, pose: [0, 0, 0.04, 0, 0, 0]}
              - {box: {size: [0.08, 0.48, 0.08]}, pose: [0, 0, 0.048, 0, 0, 0]}
            pose: [0.253, 0, 0.35, 0, 0, 0]
            collision: &door_bin
              - {box: {size: [0.09, 0.5, 0.008]}, pose: [0, 0, 0.004, 0, 0, 0]}
              - grid: {rows: 1, cols: 2, step: [0.085, 0], part: {box: {size: [0.005, 0.5, 0.072]}}}
                pose: [0, 0, 0.044, 0, 0, 0]
              - grid: {rows: 2, cols: 1, step: [0, 0.49], part: {box: {size: [0.09, 0.01, 0.072]}}}
                pose: [0, 0, 0.044, 0, 0, 0]
          - difference:
              - {box: {size: [0.09, 0.5, 0.08]}, pose: [0, 0, 0.04, 0, 0, 0]}
              - {box: {size: [0.08, 0.48, 0.08]}, pose: [0, 0, 0.048, 0, 0, 0]}
            pose: [0.253, 0, 0.7, 0, 0, 0]
            collision: *door_bin
          - difference:
              - {box: {size: [0.09, 0.5, 0.08]}, pose: [0, 0, 0.04, 0, 0, 0]}
              - {box: {size: [0.08, 0.48, 0.08]}, pose: [0, 0, 0.048, 0, 0, 0]}
            pose: [0.253, 0, 1.05, 0, 0, 0]
            collision: *door_bin
    joints:
      door: {type: revolute, parent: base, child: door, axis: [0, 0, -1], origin: [0.3, -0.3, 0, 0, 0, 0], limits: [0.0, 2.0], friction: 0.5}
    frames:
      door: {pose: [0.3, -0.3, 0, 0, 0, 0], link: door, description: hinge frame on the door}
      handle: {pose: [0.37, 0.25, 0.9, 0, 0, 0], link: door}
      door_shelf_1: {pose: [0.253, 0, 0.358, 0, 0, 0], link: door, extent: [0.08, 0.48]}
      door_shelf_2: {pose: [0.253, 0, 0.708, 0, 0, 0], link: door, extent: [0.08, 0.48]}
      door_shelf_3: {pose: [0.253, 0, 1.058, 0, 0, 0], link: door, extent: [0.08, 0.48]}
      shelf_1: {pose: [-0.06, 0, 0.555, 0, 0, 0], extent: [0.42, 0.54]}
      shelf_2: {pose: [-0.06, 0, 1.005, 0, 0, 0], extent: [0.42, 0.54]}
      top: [0, 0, 1.45, 0, 0, 0]

  # --- task C: chips can to a box on a rack (§5.4.3) ---
  chips_can:
    description: Small chips can of task C, 75 mm x 190 mm.
    category: can
    symmetry_axis: [0, 0, 1]
    mass: 0.17
    color: [0.1, 0.5, 0.2, 1.0]
    geometry:
      - union:
          - {cylinder: {radius: 0.0375, height: 0.185}, pose: [0, 0, 0.0925, 0, 0, 0]}
          - {cylinder: {radius: 0.039, height: 0.006}, pose: [0, 0, 0.187, 0, 0, 0]}
    frames:
      top: [0, 0, 0.19, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.095, 0, 0, 0]
  rack:
    description: Shelf rack 0.35 x 0.8 x 1.2 m with three shelves.
    category: furniture
    mass: 12.0
    color: [0.6, 0.45, 0.3, 1.0]
    geometry:
      - grid:
          rows: 2
          cols: 2
          step: [0.32, 0.77]
          part: {box: {size: [0.03, 0.03, 1.2]}}
        pose: [0, 0, 0.6, 0, 0, 0]
      - {box: {size: [0.35, 0.8, 0.02]}, pose: [0, 0, 0.3, 0, 0, 0]}
      - {box: {size: [0.35, 0.8, 0.02]}, pose: [0, 0, 0.7, 0, 0, 0]}
      - {box: {size: [0.35, 0.8, 0.02]}, pose: [0, 0, 1.1, 0, 0, 0]}
    frames:
      shelf_1: {pose: [0, 0, 0.31, 0, 0, 0], extent: [0.29, 0.74]}
      shelf_2: {pose: [0, 0, 0.71, 0, 0, 0], extent: [0.29, 0.74]}
      shelf_3: {pose: [0, 0, 1.11, 0, 0, 0], extent: [0.29, 0.74]}
  storage_box:
    description: Open box standing on the rack; the chips can goes inside.
    category: container
    mass: 0.5
    color: [0.85, 0.75, 0.55, 1.0]
    geometry:
      - difference:
          - {box: {size: [0.22, 0.3, 0.12]}, pose: [0, 0, 0.06, 0, 0, 0]}
          - {box: {size: [0.204, 0.284, 0.12]}, pose: [0, 0, 0.068, 0, 0, 0]}
        collision:
          - {box: {size: [0.22, 0.3, 0.008]}, pose: [0, 0, 0.004, 0, 0, 0]}
          - grid: {rows: 1, cols: 2, step: [0.212, 0], part: {box: {size: [0.008, 0.3, 0.112]}}}
            pose: [0, 0, 0.064, 0, 0, 0]
          - grid: {rows: 2, cols: 1, step: [0, 0.292], part: {box: {size: [0.22, 0.008, 0.112]}}}
            pose: [0, 0, 0.064, 0, 0, 0]
    frames:
      inside: {pose: [0, 0, 0.008, 0, 0, 0], extent: [0.204, 0.284]}
      top: [0, 0, 0.12, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]

  # --- pressing a key (§5.3.2): 45 keys, 5 rows x 9, row 0 nearest the user ---
  keyboard:
    description: Compact keyboard with 45 keys on a 19 mm pitch.
    category: device
    mass: 0.6
    color: [0.15, 0.15, 0.15, 1.0]
    geometry:
      - {box: {size: [0.2, 0.12, 0.02]}, pose: [0, 0, 0.01, 0, 0, 0]}
      - grid:
          rows: 5
          cols: 9
          step: [0.019, 0.019]
          part: {box: {size: [0.016, 0.016, 0.008]}}
        pose: [0, 0, 0.0235, 0, 0, 0]
        color: [0.85, 0.85, 0.85, 1.0]
    frame_grids:
      - prefix: key_
        rows: 5
        cols: 9
        step: [0.019, 0.019]
        origin: [0, 0, 0.0275, 0, 0, 0]
        names: [ctrl, fn, alt, space, altgr, left, down, right, enter,
                shift, z, x, c, v, b, n, m, up,
                caps, a, s, d, f, g, h, j, k,
                tab, q, w, e, r, t, y, u, i,
                esc, '1', '2', '3', '4', '5', '6', '7', '8']
    frames:
      top: [0, 0, 0.02, 0, 0, 0]

  # --- chess knight move (§5.3.1) ---
  chessboard:
    description: Chessboard 0.40 m with 45 mm squares; files a-h along +x, ranks 1-8 along +y.
    category: board
    mass: 1.0
    color: [0.35, 0.2, 0.1, 1.0]
    geometry:
      - {box: {size: [0.4, 0.4, 0.015]}, pose: [0, 0, 0.0075, 0, 0, 0]}
      - grid:
          rows: 4
          cols: 4
          step: [0.09, 0.09]
          part: {box: {size: [0.045, 0.045, 0.001]}}
        pose: [0.0225, -0.0225, 0.0155, 0, 0, 0]
        color: [0.93, 0.85, 0.7, 1.0]
      - grid:
          rows: 4
          cols: 4
          step: [0.09, 0.09]
          part: {box: {size: [0.045, 0.045, 0.001]}}
        pose: [-0.0225, 0.0225, 0.0155, 0, 0, 0]
        color: [0.93, 0.85, 0.7, 1.0]
    frame_grids:
      - labels: {cols: [a, b, c, d, e, f, g, h], rows: [1, 2, 3, 4, 5, 6, 7, 8]}
        rows: 8
        cols: 8
        step: [0.045, 0.045]
        origin: [0, 0, 0.016, 0, 0, 0]
        extent: [0.045, 0.045]
    frames:
      top: [0, 0, 0.016, 0, 0, 0]
  chess_knight:
    description: Chess knight, 60 mm.
    category: chess_piece
    mass: 0.015
    color: [0.95, 0.95, 0.9, 1.0]
    geometry:
      - union:
          - {cylinder: {radius: 0.015, height: 0.01}, pose: [0, 0, 0.005, 0, 0, 0]}
          - {frustum: {bottom_radius: 0.011, top_radius: 0.008, height: 0.021}, pose: [0, 0, 0.02, 0, 0, 0]}
          - {box: {size: [0.026, 0.012, 0.02]}, pose: [0.004, 0, 0.04, 0, -0.5, 0]}
          - {box: {size: [0.012, 0.01, 0.018]}, pose: [-0.002, 0, 0.05, 0, 0, 0]}
    frames:
      top: [0, 0, 0.059, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.022, 0, 0, 0]
  chess_pawn:
    description: Chess pawn, 45 mm.
    category: chess_piece
    mass: 0.01
    color: [0.95, 0.95, 0.9, 1.0]
    geometry:
      - union:
          - {cylinder: {radius: 0.013, height: 0.008}, pose: [0, 0, 0.004, 0, 0, 0]}
          - {frustum: {bottom_radius: 0.009, top_radius: 0.005, height: 0.026}, pose: [0, 0, 0.02, 0, 0, 0]}
          - {sphere: {radius: 0.008}, pose: [0, 0, 0.037, 0, 0, 0]}
    frames:
      top: [0, 0, 0.045, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.016, 0, 0, 0]
  chess_king:
    description: Chess king, 82 mm.
    category: chess_piece
    mass: 0.02
    color: [0.95, 0.95, 0.9, 1.0]
    geometry:
      - union:
          - {cylinder: {radius: 0.016, height: 0.011}, pose: [0, 0, 0.0055, 0, 0, 0]}
          - {frustum: {bottom_radius: 0.012, top_radius: 0.008, height: 0.051}, pose: [0, 0, 0.035, 0, 0, 0]}
          - {cylinder: {radius: 0.011, height: 0.006}, pose: [0, 0, 0.063, 0, 0, 0]}
          - {box: {size: [0.004, 0.004, 0.017]}, pose: [0, 0, 0.0735, 0, 0, 0]}
          - {box: {size: [0.012, 0.004, 0.004]}, pose: [0, 0, 0.076, 0, 0, 0]}
    frames:
      top: [0, 0, 0.082, 0, 0, 0]
      bottom: [0, 0, 0, 0, 0, 0]
      com: [0, 0, 0.03, 0, 0, 0]

  # --- lifting a chair (§5.3.2) ---
  chair:
    description: Four-legged chair, seat 0.44 m square at 0.465 m, front towards +x.
    category: furniture
    mass: 4.5
    color: [0.55, 0.35, 0.2, 1.0]
    geometry:
      - {box: {size: [0.44, 0.44, 0.03]}, pose: [0, 0, 0.45, 0, 0, 0]}
      - grid:
          rows: 2
          cols: 2
          step: [0.39, 0.39]
          part: {box: {size: [0.03, 0.03, 0.435]}}
        pose: [0, 0, 0.2175, 0, 0, 0]
      - {box: {size: [0.03, 0.03, 0.45]}, pose: [-0.195, -0.195, 0.69, 0, 0, 0]}
      - {box: {size: [0.03, 0.03, 0.45]}, pose: [-0.195, 0.195, 0.69, 0, 0, 0]}
      - {box: {size: [0.02, 0.36, 0.2]}, pose: [-0.195, 0, 0.8, 0, 0, 0]}
    frames:
      seat: {pose: [0, 0, 0.465, 0, 0, 0], extent: [0.44, 0.44]}
      backrest_top: [-0.195, 0, 0.915, 0, 0, 0]
      backrest_left: [-0.195, 0.195, 0.85, 0, 0, 0]
      backrest_right: [-0.195, -0.195, 0.85, 0, 0, 0]
      com: [-0.03, 0, 0.45, 0, 0, 0]

  # --- lifting a spoon (§5.5.2): bowl and handle tip rest on the table ---
  spoon:
    description: Table spoon, 0.175 m; pushing the bowl lifts the handle.
    category: utensil
    mass: 0.03
    color: [0.75, 0.75, 0.78, 1.0]
    geometry:
      - union:
          - difference:
              - {sphere: {radius: 0.01}, scale: [2.5, 1.7, 0.8], pose: [0, 0, 0.008, 0, 0, 0]}
              - {box: {size: [0.1, 0.1, 0.02]}, pose: [0, 0, 0.018, 0, 0, 0]}
          - {box: {size: [0.13, 0.012, 0.003]}, pose: [0.085, 0, 0.0045, 0, 0.046, 0]}
    frames:
      bowl: [0, 0, 0.008, 0, 0, 0]
      tip: [-0.025, 0, 0.004, 0, 0, 0]
      handle_end: [0.15, 0, 0.002, 0, 0, 0]
      com: [0.06, 0, 0.005, 0, 0, 0]
  spatula:
    description: Large spatula, the robot-test object of the spoon task (§5.5.2).
    category: utensil
    mass: 0.08
    color: [0.3, 0.3, 0.3, 1.0]
    geometry:
      - union:
          - {box: {size: [0.09, 0.07, 0.002]}, pose: [0, 0, 0.001, 0, 0, 0]}
          - {box: {size: [0.05, 0.016, 0.004]}, pose: [0.065, 0, 0.0085, 0, -0.25, 0]}
          - {box: {size: [0.2, 0.022, 0.012]}, pose: [0.185, 0, 0.016, 0, 0, 0]}
    frames:
      blade: [0, 0, 0.002, 0, 0, 0]
      tip: [-0.045, 0, 0.001, 0, 0, 0]
      handle_end: [0.285, 0, 0.016, 0, 0, 0]
      com: [0.12, 0, 0.01, 0, 0, 0]

  # --- furniture and obstacles ---
  table:
    description: Table 0.9 m (x) x 1.8 m (y), top at 0.72 m as in §5.2.1.
    category: furniture
    mass: 30.0
    color: [0.75, 0.6, 0.42, 1.0]
    geometry:
      - {box: {size: [0.9, 1.8, 0.03]}, pose: [0, 0, 0.705, 0, 0, 0]}
      - grid:
          rows: 2
          cols: 2
          step: [0.8, 1.7]
          part: {box: {size: [0.05, 0.05, 0.69]}}
        pose: [0, 0, 0.345, 0, 0, 0]
    frames:
      top: {pose: [0, 0, 0.72, 0, 0, 0], extent: [0.9, 1.8]}
  table_small:
    description: Side table 0.6 m (x) x 0.9 m (y), top at 0.72 m.
    category: furniture
    mass: 15.0
    color: [0.75, 0.6, 0.42, 1.0]
    geometry:
      - {box: {size: [0.6, 0.9, 0.03]}, pose: [0, 0, 0.705, 0, 0, 0]}
      - grid:
          rows: 2
          cols: 2
          step: [0.5, 0.8]
          part: {box: {size: [0.05, 0.05, 0.69]}}
        pose: [0, 0, 0.345, 0, 0, 0]
    frames:
      top: {pose: [0, 0, 0.72, 0, 0, 0], extent: [0.6, 0.9]}
  obstacle_box_large:
    description: Large box obstacle (pour-in settings 2-3, §5.2.2).
    category: obstacle
    mass: 1.0
    color: [0.6, 0.2, 0.6, 1.0]
    geometry:
      - {box: {size: [0.12, 0.12, 0.3]}, pose: [0, 0, 0.15, 0, 0, 0]}
    frames:
      top: [0, 0, 0.3, 0, 0, 0]
  obstacle_box_small:
    description: Small box obstacle (pour-in setting 3, §5.2.2).
    category: obstacle
    mass: 0.3
    color: [0.6, 0.3, 0.7, 1.0]
    geometry:
      - {box: {size: [0.06, 0.06, 0.18]}, pose: [0, 0, 0.09, 0, 0, 0]}
    frames:
      top: [0, 0, 0.18, 0, 0, 0]
  obstacle_cylinder:
    description: Cylindrical obstacle.
    category: obstacle
    mass: 0.5
    color: [0.6, 0.2, 0.6, 1.0]
    geometry:
      - {cylinder: {radius: 0.04, height: 0.25}, pose: [0, 0, 0.125, 0, 0, 0]}
    frames:
      top: [0, 0, 0.25, 0, 0, 0]
  obstacle_cylinder_small:
    description: Cylinder that blocks a crate pocket (task A3, §5.4.1).
    category: obstacle
    mass: 0.2
    color: [0.6, 0.2, 0.6, 1.0]
    geometry:
      - {cylinder: {radius: 0.03, height: 0.15}, pose: [0, 0, 0.075, 0, 0, 0]}
    frames:
      top: [0, 0, 0.15, 0, 0, 0]
