; A six-axis industrial-style arm with a parallel two-finger gripper, in metres.
;
;   pedestal -J1-> turret -J2-> upper_arm -J3-> forearm -J4-> wrist1
;            -J5-> wrist2 -J6-> wrist3 =fixed=> tool_flange =fixed=> palm
;            palm -prismatic-> finger1, finger2;  palm =fixed=> tcp
;
; Zero pose (every q = 0): the upper arm stands vertical, the forearm points
; forward along +x, and the wrist and gripper continue along +x, so the tool
; centre point is at (0.632 0 0.66) with the approach direction +x.
;
; Repeated parts share frames through a-kind-of:
;   - `pitch_link` draws every link that pitches (upper_arm, forearm, wrist2):
;     a hub around the joint axis (local z) and a beam along local +y, both
;     sized from the link's `length` and `width`;
;   - `roll_link` (a kind of the prelude's `cyl`) is wrist1, and wrist3 is a
;     kind of wrist1 with only its size, place and limits changed;
;   - finger2 is a kind of finger1 with only (side -1): its placement, its
;     drawing and its axis are expressions in `side`, so they all mirror.

; ------------------------------------------------------------- shared looks
(orange_part (color (0.96 0.47 0.05)))
(dark_part   (color (0.20 0.20 0.22)))
(steel_part  (color (0.72 0.74 0.77)))

; ------------------------------------------------------------ the pedestal
(pedestal
  (a-kind-of (cyl dark_part))
  (children (turret))
  (radius 0.12)
  (depth 0.08))

; ---------------------------------------------------- J1: base rotation
; A drum turning about the vertical, with a housing for the shoulder motor
; on top.  `shoulder_height` is where J2's axis is, above the drum's base.
(turret
  (a-kind-of (basedraw orange_part))
  (parents (pedestal))
  (radius 0.10)
  (depth 0.12)
  (shoulder_height 0.18)
  (model_point (list 0 0 (the 'depth 'pedestal)))
  (draw (progn
          (command "cylinder" '(0 0 0) (the 'radius) (the 'depth))
          (command "box" (list -0.07 -0.07 (the 'depth))
                         (list 0.07 0.07 (+ (the 'shoulder_height) 0.05)))))
  (axis (0 0 1))
  (limits (-170 170))
  (velocity 2.5)
  (effort 300))

; ------------------------------------------------------ the pitch template
; Drawn in a frame whose z is the joint axis: a hub (cylinder) around z, a
; little wider than the beam, and a beam along +y of `length`.  `tip` is the
; far end of the beam on the axis line: the next joint goes there.
(pitch_link
  (a-kind-of (basedraw orange_part))
  (half (/ (the 'width) 2.0))
  (hub_radius (+ (the 'half) 0.01))
  (tip (list 0 (the 'length) 0))
  (draw (progn
          (command "cylinder" (list 0 0 (- (the 'hub_radius)))
                   (the 'hub_radius) (* 2 (the 'hub_radius)))
          (command "box" (list (- (the 'half)) 0 (- (the 'half)))
                         (list (the 'half) (the 'length) (the 'half)))))
  (axis (0 0 1)))

; ------------------------------------------------------- J2: shoulder
; rotatex 90 turns the frame so that z (the axis) is horizontal (world -y)
; and y (the beam) points up.
(upper_arm
  (a-kind-of (pitch_link))
  (parents (turret))
  (children (forearm))
  (length 0.40)
  (width 0.09)
  (model_point (list 0 0 (the 'shoulder_height 'turret)))
  (rotatex 90)
  (limits (-100 100))
  (velocity 2.0)
  (effort 300))

; ---------------------------------------------------------- J3: elbow
; Same kind of part; rotatez -90 about the (shared) elbow axis swings the
; beam from vertical to forward, the usual zero pose of such arms.
(forearm
  (a-kind-of (pitch_link))
  (parents (upper_arm))
  (children (wrist1))
  (length 0.35)
  (width 0.07)
  (model_point (the 'tip 'upper_arm))
  (rotatez -90)
  (limits (-150 120))
  (velocity 2.5)
  (effort 150))

; --------------------------------------------------------- the roll template
; A cylinder along its joint axis (local z), from the joint forward.
(roll_link
  (a-kind-of (cyl dark_part))
  (axis (0 0 1)))

; --------------------------------------------------------- J4: wrist roll
; rotatex -90 brings z back along the forearm's beam.
(wrist1
  (a-kind-of (roll_link))
  (parents (forearm))
  (children (wrist2))
  (radius 0.04)
  (depth 0.08)
  (model_point (the 'tip 'forearm))
  (rotatex -90)
  (limits (-180 180))
  (velocity 3.5)
  (effort 40))

; -------------------------------------------------------- J5: wrist bend
(wrist2
  (a-kind-of (pitch_link))
  (parents (wrist1))
  (children (wrist3))
  (length 0.07)
  (width 0.06)
  (model_point (list 0 0 (the 'depth 'wrist1)))
  (rotatex 90)
  (limits (-120 120))
  (velocity 3.5)
  (effort 40))

; -------------------------------------------------------- J6: flange roll
; A kind of wrist1: only the size, the place and the range differ.
(wrist3
  (a-kind-of (wrist1))
  (parents (wrist2))
  (children (tool_flange))
  (radius 0.035)
  (depth 0.03)
  (model_point (the 'tip 'wrist2))
  (limits (-360 360))
  (velocity 5.0)
  (effort 20))

; ----------------------------------------------------------- tool flange
; A thin steel plate bolted to wrist3's face: fixed.
(tool_flange
  (a-kind-of (cyl steel_part))
  (parents (wrist3))
  (children (palm))
  (radius 0.045)
  (depth 0.012)
  (model_point (list 0 0 (the 'depth 'wrist3)))
  (joint fixed))

; ---------------------------------------------------------------- gripper
; The palm: a box centred on the flange axis, `span` wide along local x
; (the fingers' travel direction), standing `height` off the flange.
(palm
  (a-kind-of (basedraw dark_part))
  (parents (tool_flange))
  (children (finger1 finger2 tcp))
  (span 0.10)
  (thickness 0.04)
  (height 0.04)
  (model_point (list 0 0 (the 'depth 'tool_flange)))
  (draw (command "box"
                 (list (- (/ (the 'span) 2.0)) (- (/ (the 'thickness) 2.0)) 0)
                 (list (/ (the 'span) 2.0) (/ (the 'thickness) 2.0) (the 'height))))
  (joint fixed))

; A finger on the `side` (+1 or -1) of the palm's x axis.  At q = 0 the
; gripper is closed: the inner face is `gap` from the centre line.  q is
; each finger's opening stroke, so the axis points outwards, to its side.
(finger1
  (a-kind-of (basedraw steel_part))
  (parents (palm))
  (side 1)
  (gap 0.004)
  (finger_thickness 0.012)
  (finger_width 0.02)
  (finger_length 0.06)
  (model_point (list (* (the 'side) (the 'gap)) 0 (the 'height 'palm)))
  (draw (command "box"
                 (list 0 (- (/ (the 'finger_width) 2.0)) 0)
                 (list (* (the 'side) (the 'finger_thickness))
                       (/ (the 'finger_width) 2.0)
                       (the 'finger_length))))
  (joint prismatic)
  (axis (list (the 'side) 0 0))
  (limits (0 0.035))           ; 0 to 3.5 cm each: opening up to 7.8 cm
  (velocity 0.1)
  (effort 60))

; The other finger: everything follows from side = -1.
(finger2
  (a-kind-of (finger1))
  (parents (palm))
  (side -1))

; Tool centre point between the fingertips, 1 cm in from their ends.
(tcp
  (a-kind-of (marker))
  (parents (palm))
  (model_point (list 0 0 (+ (the 'height 'palm)
                            (- (the 'finger_length 'finger1) 0.01))))
  (joint fixed))
