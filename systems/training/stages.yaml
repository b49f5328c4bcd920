# Every training stage of the committed policies, oldest first (vpa_drake/rl/stages.py; `vpa train stages` lists
# them and prints the commands that replay one). Each stage resumed the one it names in `start`; its end checkpoint
# is `git show COMMIT:models/policy/checkpoints/<kind>_latest.pt` (the config inside it is what actually ran), and
# `recipe` is the training YAML at that commit (t6, t7 and t9 branch from t5; the tree's checkpoints are t9's and
# s8's; t5's converted one, t6's and t7's are at their commits). The stages up to t5 and s7 trained on the peer's G1
# retargeting of OMOMO subject 3's box carry beside the eight actions: that clip's source is held out since the split
# (models/library/split.yaml), so on it no policy of this file is unseen.
policies:
  - policy: policy/teacher.onnx
    stages:
      - name: t1_eight
        kind: teacher
        recipe: teacher.yaml
        start: ""
        first_iteration: 0
        last_iteration: 2508
        samples: 15409152
        commit: 7b7598e
        about: the eight actions (IK and network references) and the peer box clip, the paper's weights, 256 envs
      - name: t2_robot_relative_targets
        kind: teacher
        recipe: teacher.yaml
        start: t1_eight
        first_iteration: 2508
        last_iteration: 2956
        samples: 18161664
        commit: 76ef137
        about: reference keypoints relative to the robot's own root in the observations (a deployable policy sees its drift)
      - name: t3_keypoint_kernel
        kind: teacher
        recipe: teacher.yaml
        start: t2_robot_relative_targets
        first_iteration: 2956
        last_iteration: 4431
        samples: 27224064
        commit: af881f0
        about: keypoint kernel 0.10 m (was 0.15; the robot trailed the reference by 0.1-0.15 m on the walking carries)
      - name: t3_keypoint_kernel_more
        kind: teacher
        recipe: teacher.yaml
        start: t3_keypoint_kernel
        first_iteration: 4431
        last_iteration: 5162
        samples: 31715328
        commit: 00f547c
        about: the same recipe, longer
      - name: t4_feet
        kind: teacher
        recipe: teacher.yaml
        start: t3_keypoint_kernel_more
        first_iteration: 5162
        last_iteration: 7201
        samples: 44242944
        commit: b82e1e9
        about: feet air time -3, slip -0.5 (the feet slid 4-5 m per walking-carry clip in MuJoCo)
      - name: t5_wide
        kind: teacher
        recipe: teacher.yaml
        start: t4_feet
        first_iteration: 7201
        last_iteration: 8344
        samples: 72333312
        commit: 6f00714
        start_commit: 362a27e  # t4's checkpoint converted to the 4-frame input
        about: a 4-frame short_history input, 1024 envs; the committed teacher.onnx (8/8 in MuJoCo, 28.6 mm)
      - name: t9_contact
        kind: teacher
        recipe: teacher_contact.yaml
        start: t5_wide
        first_iteration: 8344
        last_iteration: 8843
        samples: 84596736
        commit: 5cc9318
        start_commit: eb29056  # t5's checkpoint with its config in today's keys (t5_converted)
        about: >-
          MuJoCo's stiffer contact (time constant 0.01 s), t5's objective with the gate's terms at a fifth of
          teacher.yaml's, the eight actions alone; the committed teacher.onnx (under the gate 8/8 in Drake at 31.0 mm,
          4/8 in MuJoCo; held out 1/7 at 162.4 mm). The run went on to 8,994 (6/8 in Drake at 8,952): 8,843 is kept
  - policy: policy/student.onnx
    stages:
      - name: s1
        kind: student
        recipe: student.yaml
        start: ""
        teacher: t1_eight
        first_iteration: 0
        last_iteration: 876
        samples: 5382144
        commit: 54c0cde
        about: DAgger from fresh weights
      - name: s2
        kind: student
        recipe: student.yaml
        start: s1
        teacher: t2_robot_relative_targets
        first_iteration: 0
        last_iteration: 249
        samples: 1529856
        commit: 76ef137
        about: the robot-relative target keypoints
      - name: s3
        kind: student
        recipe: student.yaml
        start: s2
        teacher: t2_robot_relative_targets
        first_iteration: 0
        last_iteration: 1832
        samples: 11255808
        commit: 01ef976
        about: the same teacher, longer
      - name: s4
        kind: student
        recipe: student.yaml
        start: s3
        teacher: t3_keypoint_kernel
        first_iteration: 0
        last_iteration: 592
        samples: 3637248
        commit: cfbd8b6
        about: from the 27.2 M teacher
      - name: s5
        kind: student
        recipe: student.yaml
        start: s4
        teacher: t3_keypoint_kernel_more
        first_iteration: 0
        last_iteration: 509
        samples: 3127296
        commit: 23f740c
        about: from the 31.7 M teacher
      - name: s6
        kind: student
        recipe: student.yaml
        start: s5
        teacher: t4_feet
        first_iteration: 0
        last_iteration: 510
        samples: 3133440
        commit: b82e1e9
        about: from the 44.2 M feet teacher
      - name: s7
        kind: student
        recipe: student.yaml
        start: s6
        teacher: t5_wide
        first_iteration: 0
        last_iteration: 510
        samples: 3133440
        commit: 6f00714
        start_commit: 362a27e  # s6's checkpoint as converted with the teacher's
        about: from the 72.3 M teacher (8/8 in Drake before the gate; 7/8 under it with the arm clearance)
      - name: s8_contact
        kind: student
        recipe: student_contact.yaml
        start: s7
        teacher: t9_contact
        first_iteration: 0
        last_iteration: 1020
        samples: 6266880
        commit: 503f4ea
        about: >-
          from t9 under the stiffer MuJoCo contact; the committed student.onnx (under the gate 8/8 in Drake at 32.8 mm,
          5/8 in MuJoCo; vpa demo 7/8 at 36.9 mm; held out 0/7 at 172.5 mm; at 510 iterations vpa demo passed 4/8)
  - policy: policy/checkpoints/teacher_latest.pt
    stages:
      - name: t6_generalist
        kind: teacher
        recipe: teacher.yaml
        start: t5_wide
        first_iteration: 8344
        last_iteration: 10239
        samples: 118904832
        commit: 230f786
        about: >-
          the gate's terms (slip -10, impact -5, torque limit -2, self-collision -100, air time -1) on the eight and the
          peer box clip to about iteration 8,800, then the motion library's train split beside the eight (no peer
          clip), adaptive starts, the wider randomisation, feet landing -10 from 9,030; not exported (0/6 held out)
      - name: t7_gate
        kind: teacher
        recipe: teacher_eight.yaml
        start: t5_wide
        first_iteration: 8344
        last_iteration: 9127
        samples: 91576320
        commit: 8a3e490
        about: >-
          the gate's terms on the eight actions alone (no peer clip, no library): teacher.yaml's weights to 8,666 (7/8
          in Drake at 8,652, tracking 36-108 mm), then keypoint tracking 6, feet slip -4, landing -4; at 8,982 7/8 in
          Drake (over_shoulder_carry's arm 0.10 s in the trunk) at 53-90 mm, 1/8 in MuJoCo (stance slip 20-77 mm);
          training's keypoint error flat at 0.089 m from 8,900 to 9,127
      - name: t5_converted
        kind: teacher
        recipe: teacher.yaml
        start: t5_wide
        first_iteration: 8344
        last_iteration: 8344
        samples: 72333312
        commit: eb29056
        about: >-
          no training: t5's checkpoint with its config in today's keys and t5's objective (models/policy/README.md),
          the committed teacher.onnx's state again, so that vpa learn fine-tunes the committed student's own teacher
      - name: t10_slip
        kind: teacher
        recipe: teacher_contact.yaml
        start: t9_contact
        first_iteration: 8843
        last_iteration: 9067
        samples: 90101760
        commit: "1625826"  # quoted: all digits would read as a number
        about: >-
          t9's recipe with the slip term at -4 (was -2); not exported. Under the gate 8/8 in Drake at 32.4 mm and 6/8
          in MuJoCo (t9: 4/8), but vpa demo 7/8 (wheelbarrow_dragging skates; t9: 8/8) and held out 0/7 at 151.2 mm
          (t9: 1/7 at 162.4). Its checkpoints swing across the gate's edges (MuJoCo / Drake: 8,995 5/8 / 8/8, 9,159
          7/8 / 7/8, 9,195 3/8 / 8/8, 9,225 4/8 / 8/8: stomping rose as skating fell); the run went on to 9,248. A
          student distilled from it (student_contact.yaml, 1,020 iterations from s8) was no better than s8: 8/8 / 4/8,
          vpa demo 7/8, held out 0/7 at 174.0 mm
