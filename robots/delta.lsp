; A delta robot: three arms 120 degrees apart, each turned down by a driven
; revolute at the base, carry a platform that stays parallel to the base. Each
; forearm parallelogram is written as its kinematic equivalent (Tsai's 3-RUU):
; at the elbow a universal joint (two revolutes through a small block: first
; about the arm's own axis, then about the axis across the rod), the rod, and
; at the platform a universal joint with the same two axes in reverse order
; (across the rod, then the arm's axis). Leg 1 carries the platform in the
; tree; legs 2 and 3 close onto it with a revolute about their arm's axis.
; Each leg lets the platform turn only about its arm's axis and across its rod,
; never about its rod; three rods in three directions hold its orientation,
; so the loops have exactly the three driven arm joints as degrees of freedom.
; With the platform parallel, leg i's wrist sits on a sphere of the rod's
; length about its elbow: the platform's centre is where the three spheres of
; radius `rod_length` about (elbow_i - platform_radius u_i) meet, below them
; (u_i the leg's outward direction). Drawn at home with the arms level and
; the platform centred under the base; an arm's angle is positive downwards.

(delta_base
  (a-kind-of (basedraw))
  (children (arm1 arm2 arm3))
  (base_radius 0.1) (arm_length 0.2) (rod_length 0.45) (platform_radius 0.04)
  ; the wrist below the elbow at home: out (along u_i, negative inwards) and down
  (out (- (the 'platform_radius) (the 'base_radius) (the 'arm_length)))
  (drop (sqrt (- (* (the 'rod_length) (the 'rod_length)) (* (the 'out) (the 'out)))))
  (draw (command "cylinder" '(0 0 0.015) 0.11 0.02)))

(arm                                    ; along its leg's u_i, turning about y
  (a-kind-of (basedraw))
  (model_point (list (* (the 'base_radius 'delta_base) (cos (* (the 'leg) (/ pi 180))))
                     (* (the 'base_radius 'delta_base) (sin (* (the 'leg) (/ pi 180))))
                     0))
  (rotatez (the 'leg))
  (axis (0 1 0))
  (limits (-60 80))
  (driven t)
  (velocity 5) (effort 20)
  (draw (command "box" '(0 -0.01 -0.01) (list (the 'arm_length 'delta_base) 0.01 0.01))))

(block                                  ; the small body of a universal joint
  (a-kind-of (basedraw))
  (limits (-90 90))
  (velocity 5) (effort 20)
  (draw (command "box" '(-0.008 -0.008 -0.008) '(0.008 0.008 0.008))))

(elbow                                  ; about the arm's axis
  (a-kind-of (block))
  (model_point (list (the 'arm_length 'delta_base) 0 0))
  (axis (0 1 0)))

(rod                                    ; along its own x, turning across itself
  (a-kind-of (basedraw))
  (rotatey (rad (atan (the 'drop 'delta_base) (the 'out 'delta_base))))
  (axis (0 0 1))
  (limits (-90 90))
  (velocity 5) (effort 20)
  (draw (command "box" '(0 -0.005 -0.005) (list (the 'rod_length 'delta_base) 0.005 0.005))))

(wrist                                  ; across the rod, at its end
  (a-kind-of (block))
  (model_point (list (the 'rod_length 'delta_base) 0 0))
  (axis (0 0 1)))

(arm1 (a-kind-of (arm)) (leg 0) (parents (delta_base)) (children (elbow1)))
(elbow1 (a-kind-of (elbow)) (parents (arm1)) (children (rod1)))
(rod1 (a-kind-of (rod)) (parents (elbow1)) (children (wrist1)))
(wrist1 (a-kind-of (wrist)) (parents (rod1)) (children (platform)))

(arm2 (a-kind-of (arm)) (leg 120) (parents (delta_base)) (children (elbow2)))
(elbow2 (a-kind-of (elbow)) (parents (arm2)) (children (rod2)))
(rod2 (a-kind-of (rod)) (parents (elbow2)) (children (wrist2)))
(wrist2
  (a-kind-of (wrist))
  (parents (rod2))
  ; meets the platform's edge 120 degrees round, turning about the arm's axis
  (closes ((platform (list (* (the 'platform_radius 'delta_base) (cos (/ (* 2 pi) 3)))
                           (* (the 'platform_radius 'delta_base) (sin (/ (* 2 pi) 3)))
                           0)
                     (0 0 0))))
  (close_axis (0 1 0)))

(arm3 (a-kind-of (arm)) (leg 240) (parents (delta_base)) (children (elbow3)))
(elbow3 (a-kind-of (elbow)) (parents (arm3)) (children (rod3)))
(rod3 (a-kind-of (rod)) (parents (elbow3)) (children (wrist3)))
(wrist3
  (a-kind-of (wrist))
  (parents (rod3))
  (closes ((platform (list (* (the 'platform_radius 'delta_base) (cos (/ (* 4 pi) 3)))
                           (* (the 'platform_radius 'delta_base) (sin (/ (* 4 pi) 3)))
                           0)
                     (0 0 0))))
  (close_axis (0 1 0)))

(platform                               ; about leg 1's arm axis; drawn round its centre
  (a-kind-of (basedraw))
  (parents (wrist1))
  (children (tool))
  (rotatey (- (rad (atan (the 'drop 'delta_base) (the 'out 'delta_base)))))
  (local_point (list (the 'platform_radius 'delta_base) 0 0))
  (axis (0 1 0))
  (limits (-180 180))
  (velocity 5) (effort 20)
  (draw (command "cylinder" '(0 0 -0.01) (+ (the 'platform_radius 'delta_base) 0.01) 0.01)))

(tool                                   ; the platform's centre
  (a-kind-of (marker))
  (parents (platform)))
