; A four-axis SCARA arm, in metres.
;
;   base --(revolute z)--> arm1 --(revolute z)--> arm2
;        --(prismatic -z)--> quill --(revolute z)--> tool --(fixed)--> tcp
;
; The two horizontal arm links share one template, `scara_link`: its drawing
; and its `tip` (where the next part attaches) are expressions in the link's
; own `length`, `width` and `thickness`, read late with (the 'slot).  So arm1
; only gives numbers, and arm2 is a kind of arm1 that states only what
; differs: length, width, colour, limits and where it sits.
;
; In the pose the file describes (every q = 0) both links point along +x,
; the quill is fully raised and the suction cup's mouth (tcp) is at
; (0.65 0 0.21).

; ---------------------------------------------------------------- the base
; A floor plate with a column on it; the column's height is a slot, so the
; first joint can be placed on top of it by expression.
(base
  (a-kind-of (basedraw))
  (children (arm1))
  (plate 0.30)                 ; side of the square floor plate
  (plate_thickness 0.03)
  (column_radius 0.08)
  (column_height 0.40)         ; floor to the top of the column
  (draw (progn
          (command "box"
                   (list (- (/ (the 'plate) 2.0)) (- (/ (the 'plate) 2.0)) 0)
                   (list (/ (the 'plate) 2.0) (/ (the 'plate) 2.0) (the 'plate_thickness)))
          (command "cylinder" (list 0 0 (the 'plate_thickness))
                   (the 'column_radius)
                   (- (the 'column_height) (the 'plate_thickness)))))
  (color (0.25 0.25 0.28)))

; ------------------------------------------------- the arm-link template
; A flat link lying along +x from its joint: a box with a round hub at each
; end (cylinders of the link's half width).  Not part of the tree itself:
; every slot it uses comes from whoever is a kind of it.
(scara_link
  (a-kind-of (basedraw))
  (half_width (/ (the 'width) 2.0))
  ; top face of the distal hub: the next link stacks here
  (tip (list (the 'length) 0 (the 'thickness)))
  (draw (progn
          (command "box"
                   (list 0 (- (the 'half_width)) 0)
                   (list (the 'length) (the 'half_width) (the 'thickness)))
          (command "cylinder" '(0 0 0) (the 'half_width) (the 'thickness))
          (command "cylinder" (list (the 'length) 0 0)
                   (the 'half_width) (the 'thickness))))
  (joint revolute)
  (axis (0 0 1))
  (velocity 3.0)               ; rad/s
  (effort 60))                 ; N m

; ---------------------------------------------------------- the two links
; Inner link: on top of the column, turning about the vertical.
(arm1
  (a-kind-of (scara_link))
  (parents (base))
  (children (arm2))
  (length 0.35)
  (width 0.10)
  (thickness 0.06)
  (model_point (list 0 0 (the 'column_height 'base)))
  (limits (-130 130))
  (color (0.95 0.55 0.10)))

; Outer link: a kind of arm1 (so it inherits the template through it, and
; arm1's thickness), shorter and narrower, stacked on arm1's tip.
(arm2
  (a-kind-of (arm1))
  (parents (arm1))
  (children (quill))
  (length 0.30)
  (width 0.08)
  (model_point (the 'tip 'arm1))
  (limits (-145 145))
  (color (0.95 0.70 0.20)))

; ----------------------------------------------------------------- quill
; The vertical spline shaft through the end of arm2.  It is the prelude's
; `cyl` (drawn from its bottom end up), and `local_point` puts its joint
; 6 cm below its top: that point sits on arm2's tip, so the shaft sticks up
; above the arm and hangs below it.  Positive q lowers it (axis -z).
(quill
  (a-kind-of (cyl))
  (parents (arm2))
  (children (tool))
  (radius 0.015)
  (depth 0.32)
  (local_point (list 0 0 (- (the 'depth) 0.06)))
  (model_point (list (the 'length 'arm2) 0 (the 'thickness 'arm2)))
  (joint prismatic)
  (axis (0 0 -1))
  (limits (0 0.15))            ; 15 cm of stroke, metres
  (velocity 0.5)               ; m/s
  (effort 150)                 ; N
  (color (0.80 0.80 0.85)))

; ------------------------------------------------------------------ tool
; A roll axis at the bottom of the quill carrying a flange and a suction
; cup (a cone, wide end down).  The drawing's origin is the cup's mouth;
; local_point puts the joint on the flange's top face, 5 cm above it.
(tool
  (a-kind-of (basedraw))
  (parents (quill))
  (children (tcp))
  (flange_radius 0.03)
  (flange_thickness 0.02)
  (cup_radius 0.022)
  (cup_depth 0.03)
  (local_point (list 0 0 (+ (the 'cup_depth) (the 'flange_thickness))))
  (model_point (0 0 0))        ; bottom end of the quill's drawing
  (draw (progn
          (command "cone" '(0 0 0) (the 'cup_radius) (the 'cup_depth))
          (command "cylinder" (list 0 0 (the 'cup_depth))
                   (the 'flange_radius) (the 'flange_thickness))))
  (axis (0 0 1))
  (limits (-360 360))
  (velocity 6.0)
  (effort 5)
  (color (0.15 0.15 0.15)))

; Tool centre point: an empty frame at the cup's mouth.
(tcp
  (a-kind-of (marker))
  (parents (tool))
  (joint fixed))
