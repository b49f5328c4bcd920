# The paper's 30 construction actions as data (loaded by catalogue.py; unknown keys are errors).
#
# Each action: a lower body (parametric gait / stand from gait.yaml, its pace as a multiple of natural
# cadence), an upper-body posture (below), and optionally a real recording under ../shared/data
# (`use: whole` = the recording itself, `use: lower` = its lower body under the authored posture).
# `source` picks the default: "parametric" (identical on every machine; the eight evaluated actions) or
# "recording" (falls back to the parametric stand-in when the file is absent).
#
# Posture vectors are in the trunk frame (x forward, y toward that arm's own side, z up), wrist targets
# relative to the shoulder joint in arm lengths (shoulder to wrist, elbow straight).
fps: 30
postures:
  free:
    load: {mode: swing}
    other: {mode: swing}
  jog:
    lean_deg: 6
    load: {mode: swing, swing_gain: 1.2, flex_deg: 8, elbow_deg: 80}
    other: {mode: swing, swing_gain: 1.2, flex_deg: 8, elbow_deg: 80}
  flagger:  # one arm raised, waving the flag side to side above the head; the other hangs
    twist_deg: 0
    load: {mode: hold, hand: [0.2, 0.38, 0.74], elbow: [0.3, 1.0, 0.0], wave: [0.0, 0.3, 0.06], wave_hz: 0.8}
    other: {mode: swing}
  wheelbarrow_push:  # both hands low and forward on the handles, arms nearly straight, trunk forward
    lean_deg: 12
    twist_deg: 1
    load: {mode: hold, hand: [0.5, 0.12, -0.8], elbow: [-1.0, 0.4, 0.0]}
    other: {mode: hold, hand: [0.5, 0.12, -0.8], elbow: [-1.0, 0.4, 0.0]}
  wheelbarrow_drag:  # the same grip, leaning back to pull while stepping backwards
    lean_deg: -4
    twist_deg: 1
    load: {mode: hold, hand: [0.48, 0.12, -0.82], elbow: [-1.0, 0.4, 0.0]}
    other: {mode: hold, hand: [0.48, 0.12, -0.82], elbow: [-1.0, 0.4, 0.0]}
  over_shoulder:  # a sack on one shoulder: that hand on top of it, the other hand crossing to steady it
    lean_deg: 5
    side_lean_deg: 5
    twist_deg: 2
    load: {mode: hold, hand: [0.12, 0.0, 0.28], elbow: [0.7, 0.7, -0.3]}
    other: {mode: hold, hand: [0.36, -0.62, 0.1], elbow: [0.2, 0.3, -1.0]}
  pipe_shoulder:  # a pipe resting on one shoulder, that hand gripping it in front of the shoulder
    lean_deg: 3
    side_lean_deg: 3
    twist_deg: 2
    load: {mode: hold, hand: [0.32, -0.05, 0.1], elbow: [0.0, 0.3, -1.0]}
    other: {mode: swing}
  rod_side:  # a steel rod in one hand, arm hanging at the side; trunk leans away, free arm out
    side_lean_deg: 4
    load: {mode: hold, hand: [0.06, 0.12, -0.97], elbow: [-1.0, 0.2, 0.0]}
    other: {mode: swing, abduct_deg: 14}
  block_waist:  # a concrete block held with both hands at the waist, elbows bent, leaning back a little
    lean_deg: -3
    twist_deg: 1
    load: {mode: hold, hand: [0.5, -0.05, -0.62], elbow: [-0.4, 0.6, -1.0]}
    other: {mode: hold, hand: [0.5, -0.05, -0.62], elbow: [-0.4, 0.6, -1.0]}
  panel_front:  # a wood panel held in front at lower-chest height by its side edges
    lean_deg: -2
    twist_deg: 1
    load: {mode: hold, hand: [0.42, 0.06, -0.4], elbow: [-0.5, 0.8, -0.6]}
    other: {mode: hold, hand: [0.42, 0.06, -0.4], elbow: [-0.5, 0.8, -0.6]}
  back_carry:  # a load on the back, hands on the shoulder straps, trunk forward
    lean_deg: 15
    twist_deg: 2
    load: {mode: hold, hand: [0.22, -0.12, -0.3], elbow: [0.0, 0.5, -1.0]}
    other: {mode: hold, hand: [0.22, -0.12, -0.3], elbow: [0.0, 0.5, -1.0]}
  overhead:  # both hands above the head holding a load up
    load: {mode: hold, hand: [0.15, -0.12, 0.93], elbow: [0.2, 1.0, 0.0]}
    other: {mode: hold, hand: [0.15, -0.12, 0.93], elbow: [0.2, 1.0, 0.0]}
  lift_low:  # hands from the floor (squat) to the waist, both arms
    lean_deg: 10
    lean_b_deg: 35
    load: {mode: hold, hand: [0.45, -0.05, -0.65], hand_b: [0.3, -0.02, -0.95], elbow: [-0.5, 0.7, -0.5]}
    other: {mode: hold, hand: [0.45, -0.05, -0.65], hand_b: [0.3, -0.02, -0.95], elbow: [-0.5, 0.7, -0.5]}
  bend_reach:  # bending forward from the hips, hands reaching toward the ground
    lean_deg: 5
    lean_b_deg: 65
    load: {mode: hold, hand: [0.2, 0.05, -0.95], hand_b: [0.35, 0.0, -0.92], elbow: [-1.0, 0.3, 0.0]}
    other: {mode: hold, hand: [0.2, 0.05, -0.95], hand_b: [0.35, 0.0, -0.92], elbow: [-1.0, 0.3, 0.0]}
  stack:  # lifting from low to chest height in front
    lean_deg: 10
    lean_b_deg: 30
    load: {mode: hold, hand: [0.6, -0.05, -0.15], hand_b: [0.3, -0.02, -0.95], elbow: [-0.5, 0.8, -0.6]}
    other: {mode: hold, hand: [0.6, -0.05, -0.15], hand_b: [0.3, -0.02, -0.95], elbow: [-0.5, 0.8, -0.6]}
  position:  # a held part lowered into place in front
    lean_deg: 8
    lean_b_deg: 20
    load: {mode: hold, hand: [0.55, -0.1, -0.45], hand_b: [0.55, -0.1, -0.75], elbow: [-0.5, 0.7, -0.6]}
    other: {mode: hold, hand: [0.55, -0.1, -0.45], hand_b: [0.55, -0.1, -0.75], elbow: [-0.5, 0.7, -0.6]}
  dump:  # wheelbarrow handles lifted and pushed up to tip the load
    lean_deg: 12
    lean_b_deg: 5
    load: {mode: hold, hand: [0.38, 0.12, -0.88], hand_b: [0.7, 0.12, -0.4], elbow: [-1.0, 0.4, 0.0]}
    other: {mode: hold, hand: [0.38, 0.12, -0.88], hand_b: [0.7, 0.12, -0.4], elbow: [-1.0, 0.4, 0.0]}
  cable_pull:  # hand over hand pulling a cable toward the body, leaning back
    lean_deg: -8
    lean_b_deg: -14
    load: {mode: hold, hand: [0.85, -0.15, -0.25], hand_b: [0.35, -0.1, -0.55], elbow: [-0.6, 0.6, -0.6]}
    other: {mode: hold, hand: [0.35, -0.1, -0.55], hand_b: [0.85, -0.15, -0.25], elbow: [-0.6, 0.6, -0.6]}
  pipe_roll:  # crouched, both hands low in front pushing a pipe back and forth
    lean_deg: 25
    load: {mode: hold, hand: [0.5, 0.0, -0.8], elbow: [-1.0, 0.5, 0.0], wave: [0.15, 0.0, 0.0], wave_hz: 0.5}
    other: {mode: hold, hand: [0.5, 0.0, -0.8], elbow: [-1.0, 0.5, 0.0], wave: [0.15, 0.0, 0.0], wave_hz: 0.5}
  tip:  # pushing a heavy object over at chest height
    lean_deg: 10
    lean_b_deg: 22
    load: {mode: hold, hand: [0.55, -0.05, -0.2], hand_b: [0.85, -0.05, -0.15], elbow: [-0.6, 0.8, -0.5]}
    other: {mode: hold, hand: [0.55, -0.05, -0.2], hand_b: [0.85, -0.05, -0.15], elbow: [-0.6, 0.8, -0.5]}
  paint:  # a roller moved up and down on a wall in front, one hand
    load: {mode: hold, hand: [0.7, -0.1, 0.2], elbow: [-0.3, 0.8, -1.0], wave: [0.0, 0.0, 0.3], wave_hz: 0.6}
    other: {mode: swing}
  sweep:  # bent over, both hands on a scraper sweeping forward and back
    lean_deg: 30
    load: {mode: hold, hand: [0.5, -0.15, -0.75], elbow: [-1.0, 0.5, 0.0], wave: [0.2, 0.0, 0.0], wave_hz: 0.7}
    other: {mode: hold, hand: [0.35, -0.15, -0.85], elbow: [-1.0, 0.5, 0.0], wave: [0.2, 0.0, 0.0], wave_hz: 0.7}
  rebar_hold:  # a vertical rebar held steady with both hands at waist height in front
    load: {mode: hold, hand: [0.45, -0.25, -0.55], elbow: [-0.5, 0.7, -0.8]}
    other: {mode: hold, hand: [0.45, -0.25, -0.4], elbow: [-0.5, 0.7, -0.8]}
suites:
  eight: [flagger_signaling, wheelbarrow_pushing, over_shoulder_carry, steel_rod_carry, concrete_block_carry,
          wheelbarrow_dragging, wood_panel_carry, pipe_carry]
actions:
  - name: uneven_ground_walking
    description: walking over rough worksite ground (stand-in flat gait with higher steps, slower)
    body_parts: [legs, ankles, trunk]
    lower: {mode: walk, pace: [0.8, 0.9], amplitude: 1.1}
    posture: free
    source: recording
    recording: {file: mocap/bvh/old_13_000.bvh, use: whole}
  - name: foot_probing
    description: standing and testing the ground ahead with one foot (stand-in; probing foot not modelled)
    body_parts: [legs, ankles]
    lower: {mode: stand}
    posture: free
  - name: jogging
    description: jogging across the site (stand-in fast walk, no flight phase)
    body_parts: [legs, trunk, arms]
    lower: {mode: walk, pace: [1.25, 1.4]}
    posture: jog
  - name: worksite_pacing
    description: starting, walking and stopping along the site
    body_parts: [legs, trunk]
    lower: {mode: walk, pace: [0.9, 1.0]}
    posture: free
    source: recording
    recording: {file: mocap/bvh/131_01.bvh, use: whole}
  - name: forward_bending
    description: bending forward from the hips toward the ground and back up
    body_parts: [lower back, hips, hamstrings]
    lower: {mode: stand, cycle_hz: 0.25, squat_depth: 0.15}
    posture: bend_reach
  - name: turning_with_load
    description: carrying a block and turning (stand-in walks straight)
    body_parts: [trunk, arms, legs]
    lower: {mode: walk, pace: [0.8, 0.9]}
    posture: block_waist
    load_side: both
  - name: flagger_signaling
    description: standing and waving a flag overhead to direct traffic
    body_parts: [shoulders, arms]
    lower: {mode: stand}
    posture: flagger
    evaluated: true
    duration_s: [6.0, 9.0]
  - name: squat_lifting
    description: squatting to lift a load from the floor to the waist
    body_parts: [knees, hips, lower back, arms]
    lower: {mode: stand, cycle_hz: 0.2, squat_depth: 0.9}
    posture: lift_low
    load_side: both
    source: recording
    recording: {file: mocap/bvh/crouch_mocapbank.bvh, use: whole}
  - name: overhead_lifting_holding
    description: lifting a load overhead and holding it there
    body_parts: [shoulders, arms, trunk]
    lower: {mode: stand}
    posture: overhead
    load_side: both
  - name: concrete_block_carry
    description: walking with a concrete block held in both hands at the waist
    body_parts: [arms, lower back, legs]
    lower: {mode: walk, pace: [0.8, 0.92]}
    posture: block_waist
    load_side: both
    evaluated: true
    recording: {file: mocap/omomo/sub3_largebox_003.npz, use: lower}
  - name: over_shoulder_carry
    description: walking with a sack carried over one shoulder, both hands steadying it
    body_parts: [shoulders, neck, trunk, legs]
    lower: {mode: walk, pace: [0.82, 0.95]}
    posture: over_shoulder
    evaluated: true
    recording: {file: mocap/bvh/neutral_01_000.bvh, use: lower}
  - name: back_carry
    description: walking with a load on the back, hands on the straps
    body_parts: [back, shoulders, legs]
    lower: {mode: walk, pace: [0.8, 0.9]}
    posture: back_carry
    load_side: both
  - name: steel_rod_carry
    description: walking with a steel rod carried in one hand at the side
    body_parts: [one arm, shoulder, trunk side]
    lower: {mode: walk, pace: [0.88, 1.0]}
    posture: rod_side
    evaluated: true
    recording: {file: mocap/bvh/neutral_01_000.bvh, use: lower}
  - name: pipe_carry
    description: walking with a pipe resting on one shoulder, steadied by that hand
    body_parts: [shoulder, neck, arm, legs]
    lower: {mode: walk, pace: [0.85, 0.98]}
    posture: pipe_shoulder
    evaluated: true
    recording: {file: mocap/bvh/neutral_01_000.bvh, use: lower}
  - name: box_lifting
    description: picking up a large box, carrying it a few metres and setting it down
    body_parts: [arms, back, legs]
    lower: {mode: stand, cycle_hz: 0.2, squat_depth: 0.7}
    posture: lift_low
    load_side: both
    source: recording
    recording: {file: mocap/omomo/sub3_largebox_003.npz, use: whole}
  - name: wood_panel_carry
    description: walking with a wood panel held in front by its side edges
    body_parts: [arms, shoulders, legs]
    lower: {mode: walk, pace: [0.82, 0.95]}
    posture: panel_front
    load_side: both
    evaluated: true
    recording: {file: mocap/bvh/neutral_01_000.bvh, use: lower}
  - name: stair_ascending
    description: stepping up onto boxes / stairs (stand-in flat gait)
    body_parts: [knees, hips, legs]
    lower: {mode: walk, pace: [0.75, 0.85], amplitude: 1.15}
    posture: free
    source: recording
    recording: {file: mocap/climb/mocap_climb_seq_0_f900-3700.npz, use: whole, end_s: 10.0}
  - name: stair_descending
    description: stepping down stairs / from boxes (stand-in flat gait)
    body_parts: [knees, ankles, legs]
    lower: {mode: walk, pace: [0.75, 0.85]}
    posture: free
    source: recording
    recording: {file: mocap/climb/mocap_climb_seq_1_f0-2422.npz, use: whole, end_s: 10.0}
  - name: ramp_ascending
    description: walking up a ramp (stand-in flat gait leaning forward)
    body_parts: [legs, trunk]
    lower: {mode: walk, pace: [0.8, 0.9]}
    posture: back_carry
    load_side: both
  - name: set_in_place_positioning
    description: lowering a held part into its final position in front
    body_parts: [arms, shoulders, back]
    lower: {mode: stand, cycle_hz: 0.2, squat_depth: 0.3}
    posture: position
    load_side: both
  - name: material_stacking
    description: lifting material from low to chest height onto a stack
    body_parts: [arms, back, knees]
    lower: {mode: stand, cycle_hz: 0.18, squat_depth: 0.6}
    posture: stack
    load_side: both
  - name: wheelbarrow_dragging
    description: walking backwards pulling a wheelbarrow by its handles
    body_parts: [arms, shoulders, back, legs]
    lower: {mode: walk_backward, pace: [0.72, 0.85], amplitude: 0.85}
    posture: wheelbarrow_drag
    load_side: both
    evaluated: true
  - name: wheelbarrow_pushing
    description: walking forward pushing a wheelbarrow, hands low on the handles
    body_parts: [arms, shoulders, back, legs]
    lower: {mode: walk, pace: [0.82, 0.95]}
    posture: wheelbarrow_push
    load_side: both
    evaluated: true
    recording: {file: mocap/bvh/neutral_01_000.bvh, use: lower}
  - name: material_dumping
    description: lifting the wheelbarrow handles to tip out the load
    body_parts: [arms, shoulders, back]
    lower: {mode: stand, cycle_hz: 0.2, squat_depth: 0.2}
    posture: dump
    load_side: both
  - name: cable_pulling
    description: pulling a cable hand over hand, leaning back
    body_parts: [arms, back, legs]
    lower: {mode: stand, cycle_hz: 0.4, squat_depth: 0.15}
    posture: cable_pull
    load_side: both
  - name: pipe_rolling
    description: crouched, rolling a pipe on the ground with both hands
    body_parts: [arms, back, knees]
    lower: {mode: stand, cycle_hz: 0.0, squat_depth: 0.0}
    posture: pipe_roll
    load_side: both
  - name: heavy_object_tipping
    description: pushing a heavy object at chest height until it tips over
    body_parts: [arms, shoulders, back, legs]
    lower: {mode: stand, cycle_hz: 0.2, squat_depth: 0.25}
    posture: tip
    load_side: both
  - name: painting
    description: rolling paint onto a wall in front with one hand
    body_parts: [shoulder, arm]
    lower: {mode: stand}
    posture: paint
  - name: mortar_cleaning_up
    description: bent over, scraping and sweeping up mortar
    body_parts: [back, arms]
    lower: {mode: stand, cycle_hz: 0.0, squat_depth: 0.0}
    posture: sweep
  - name: rebar_holding
    description: holding a vertical rebar steady with both hands while it is tied
    body_parts: [arms, shoulders]
    lower: {mode: stand}
    posture: rebar_hold
    load_side: both
