; The paper's Table 2 ("an example of inheritance"), as printed.
; robot lists children body and head that the paper never defines, so this
; program does not compile: `robosim check` points at both names.

(basedraw
  (local_point (0 0 0))
  (model_point (0 0 0))
  (rotate 0))

(robot
  (a-kind-of (basedraw
    rect))
  (children (arm1 body
    head))
  (width 5)
  (height 8)
  (length 5)
  (rotatez 0))

(arm1
  (a-kind-of (box0))
  (children (arm2))
  (parents (robot))
  (width 5)
  (height 0.3)
  (length 1)
  (local_point (-2 0 0))
  (model_point (0 0 2))
  (rotatez 45))

(arm2
  (a-kind-of (arm1))
  (parents (arm1))
  (model_point (2 0 0))
  (rotatez 90))
