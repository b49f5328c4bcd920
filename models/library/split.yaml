# The motion library's split by whole source file, grouped by subject (vpa_drake/library/split.py). Clips of a
# held-out group are used by no learned stage: not the retargeting network, not the policies (the pose lifter
# was trained before this split existed, on every shared mocap file: see models/pose/README.md), and are scored
# as "unseen". Every other real clip, and every generated one, is "train". Groups are named in
# vpa_drake/library/sources.py. Chosen so that the held-out set has what a user brings most: plain walks of
# people the policy never saw (CMU subject 131, the Vicon walker, Meredith), a crouch, a box carry by another
# subject (OMOMO), and every video.
heldout_groups:
  - cmu_131          # 131_01, 131_02: start, walk, stop
  - vicon_matt       # Vicon_sub_labels_fullbody_walk.c3d
  - meredith         # walk_meredith.bvh
  - mocapbank        # crouch_mocapbank.bvh
  - omomo_sub3       # sub3_largebox_003.npz (and the peer's G1 retargeting of it)
  - video            # every shared video
