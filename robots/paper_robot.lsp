; The robot of the paper (Table 4), with only its typo fixed: arm3 has (width 1)
; where the paper printed (width1). This is the robot `robosim demo` builds.

(robot
  (a-kind-of (basedraw box0))
  (children (arm1))
  (width 2)
  (height 0.5)
  (length 3)
  (rotatez 0))

(arm1
  (a-kind-of (cyl))
  (children (arm2))
  (parents (robot))
  (depth 5)
  (radius 0.3)
  (local_point (0 0 0))
  (model_point (0 0 1)))

(arm2
  (a-kind-of (cyl))
  (children (arm3))
  (parents (arm1))
  (depth 2)
  (radius 0.3)
  (model_point (0 0 4))
  (local_point (0 0 1))
  (rotatex 90))

(arm3
  (a-kind-of (box0))
  (parents (arm2))
  (children (arm4))
  (width 1)
  (height 0.5)
  (length 5)
  (model_point (0 0 -0.5))
  (local_point (0 0 0))
  (rotatez 45))

(arm4
  (a-kind-of (arm3))
  (parents (arm3))
  (children ())
  (model_point (0 4 -0.5))
  (rotatez 90))
