; A small four-wheeled mobile base carrying a lift mast with a tray, a
; beacon on the mast and a pan camera at the front.  Metres.
;
;   chassis -continuous-> wheel_fl, wheel_fr, wheel_rl, wheel_rr
;   chassis =fixed=> mast =fixed=> beacon (a cone)
;                         -prismatic-> carriage =fixed=> tray_top
;   chassis -revolute-> camera_pan =fixed=> camera (a sphere)
;
; The chassis frame is on the floor under the middle of the robot, x
; forward, z up.  The four wheels share one frame, `wheel`; each wheel
; states only which corner it is on, (fore +-1) and (side +-1), and its
; place is computed from the chassis's dimensions.

; ----------------------------------------------------------------- chassis
(chassis
  (a-kind-of (basedraw))
  (children (wheel_fl wheel_fr wheel_rl wheel_rr mast camera_pan))
  (length 0.50)                ; along x
  (width 0.34)                 ; along y, between the wheels
  (height 0.12)
  (clearance 0.04)             ; floor to the underside
  (wheel_radius 0.08)
  (wheel_width 0.05)
  (wheelbase 0.34)             ; front axle to rear axle
  (top (+ (the 'clearance) (the 'height)))
  (draw (command "box"
                 (list (- (/ (the 'length) 2.0)) (- (/ (the 'width) 2.0)) (the 'clearance))
                 (list (/ (the 'length) 2.0) (/ (the 'width) 2.0) (the 'top))))
  (color (0.15 0.35 0.70)))

; ------------------------------------------------------------------ wheels
; One wheel: a tyre and a hub, drawn around the axle (local z) and centred
; on it.  rotatex -90 turns local z to the chassis's +y, so a positive
; wheel speed drives the robot forward.  The axle sits at wheel-radius
; height, just outside the chassis side on `side`, half a wheelbase to
; the `fore` end.
(wheel
  (a-kind-of (basedraw))
  (radius (the 'wheel_radius 'chassis))
  (tyre_width (the 'wheel_width 'chassis))
  (model_point (list (* (the 'fore) (/ (the 'wheelbase 'chassis) 2.0))
                     (* (the 'side) (+ (/ (the 'width 'chassis) 2.0)
                                       (/ (the 'tyre_width) 2.0)
                                       0.005))
                     (the 'radius)))
  (rotatex -90)
  (draw (progn
          (command "cylinder" (list 0 0 (- (/ (the 'tyre_width) 2.0)))
                   (the 'radius) (the 'tyre_width))
          (command "cylinder" (list 0 0 (- (/ (the 'tyre_width) 2.0) 0.004))
                   (* 0.45 (the 'radius)) (+ (the 'tyre_width) 0.008))))
  (joint continuous)
  (axis (0 0 1))
  (velocity 20)                ; rad/s: about 1.6 m/s on the floor
  (effort 8)
  (color (0.08 0.08 0.08)))

(wheel_fl (a-kind-of (wheel)) (parents (chassis)) (fore 1)  (side 1))
(wheel_fr (a-kind-of (wheel)) (parents (chassis)) (fore 1)  (side -1))
(wheel_rl (a-kind-of (wheel)) (parents (chassis)) (fore -1) (side 1))
(wheel_rr (a-kind-of (wheel)) (parents (chassis)) (fore -1) (side -1))

; -------------------------------------------------------------------- mast
; A square column on the rear of the chassis top (the prelude's box0,
; drawn from its corner; local_point puts its frame at its foot's centre).
(mast
  (a-kind-of (box0))
  (parents (chassis))
  (children (beacon carriage))
  (width 0.06)
  (length 0.06)
  (height 0.60)
  (local_point (list (/ (the 'width) 2.0) (/ (the 'length) 2.0) 0))
  (model_point (list -0.18 0 (the 'top 'chassis)))
  (joint fixed)
  (color (0.60 0.62 0.65)))

; A warning beacon on top of the mast: the prelude's cone.  Its model_point
; is in the mast's drawing frame, whose origin is the mast's corner.
(beacon
  (a-kind-of (cone0))
  (parents (mast))
  (radius 0.03)
  (depth 0.06)
  (model_point (list (/ (the 'width 'mast) 2.0) (/ (the 'length 'mast) 2.0)
                     (the 'height 'mast)))
  (joint fixed)
  (color (1.0 0.60 0.0)))

; ---------------------------------------------------------------- the lift
; A carriage running up the front face of the mast: a back plate and a
; tray.  Its frame is where the plate meets the mast, at the tray's
; underside; q lifts it.
(carriage
  (a-kind-of (basedraw))
  (parents (mast))
  (children (tray_top))
  (tray_depth 0.25)            ; how far the tray reaches forward
  (tray_width 0.24)
  (tray_thickness 0.012)
  (plate_height 0.10)
  (model_point (list (the 'width 'mast) (/ (the 'length 'mast) 2.0) 0.02))
  (draw (progn
          (command "box" (list 0 (- (/ (the 'tray_width) 2.0)) 0)
                         (list 0.012 (/ (the 'tray_width) 2.0) (the 'plate_height)))
          (command "box" (list 0 (- (/ (the 'tray_width) 2.0)) 0)
                         (list (the 'tray_depth) (/ (the 'tray_width) 2.0)
                               (the 'tray_thickness)))))
  (joint prismatic)
  (axis (0 0 1))
  (limits (0 0.40))            ; 40 cm of lift
  (velocity 0.15)
  (effort 200)
  (color (0.85 0.85 0.20)))

; The middle of the tray's top surface: where a load would sit.
(tray_top
  (a-kind-of (marker))
  (parents (carriage))
  (model_point (list (/ (the 'tray_depth 'carriage) 2.0) 0
                     (the 'tray_thickness 'carriage)))
  (joint fixed))

; ------------------------------------------------------------------ camera
; A pan head at the front of the chassis top (the prelude's cyl) with a
; spherical camera dome on it (the prelude's sphere0).
(camera_pan
  (a-kind-of (cyl))
  (parents (chassis))
  (children (camera))
  (radius 0.025)
  (depth 0.04)
  (model_point (list 0.20 0 (the 'top 'chassis)))
  (axis (0 0 1))
  (limits (-90 90))
  (velocity 1.5)
  (effort 2)
  (color (0.20 0.20 0.20)))

(camera
  (a-kind-of (sphere0))
  (parents (camera_pan))
  (radius 0.03)
  (model_point (list 0 0 (+ (the 'depth 'camera_pan) (the 'radius))))
  (joint fixed)
  (color (0.10 0.10 0.10 0.85)))
