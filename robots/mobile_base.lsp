; A mobile base on a planar joint carrying a three-joint arm.  Metres.
;
;   world -planar-> base -revolute-> turret -revolute-> upper_arm
;                        -revolute-> forearm =fixed=> tool
;
; The base moves on the floor: -j base="X Y THETA" puts it at x, y (m) and
; turns it THETA degrees about z (fk; the other commands keep it at home).
; The turret turns about z on the front of the base, the shoulder and the
; elbow pitch about y.

(base
  (a-kind-of (basedraw))
  (children (turret))
  (joint planar)
  (length 0.60)
  (width 0.40)
  (height 0.20)
  (draw (command "box"
                 (list (- (/ (the 'length) 2.0)) (- (/ (the 'width) 2.0)) 0)
                 (list (/ (the 'length) 2.0) (/ (the 'width) 2.0) (the 'height))))
  (color (0.15 0.35 0.70)))

(turret
  (a-kind-of (cyl))
  (parents (base))
  (children (upper_arm))
  (radius 0.06)
  (depth 0.10)
  (model_point (list 0.15 0 (the 'height 'base)))
  (axis (0 0 1))
  (limits (-170 170))
  (color (0.60 0.62 0.65)))

(upper_arm
  (a-kind-of (cyl))
  (parents (turret))
  (children (forearm))
  (radius 0.03)
  (depth 0.40)
  (model_point (list 0 0 (the 'depth 'turret)))
  (axis (0 1 0))
  (limits (-90 90))
  (color (0.85 0.85 0.20)))

(forearm
  (a-kind-of (cyl))
  (parents (upper_arm))
  (children (tool))
  (radius 0.025)
  (depth 0.30)
  (model_point (list 0 0 (the 'depth 'upper_arm)))
  (axis (0 1 0))
  (limits (-150 150))
  (color (0.85 0.85 0.20)))

(tool
  (a-kind-of (marker))
  (parents (forearm))
  (model_point (list 0 0 (the 'depth 'forearm))))
