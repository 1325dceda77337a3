; robosim prelude: the frames the paper uses but never prints.
; Written in the language itself; a program may redefine any of them.

; Placement defaults (the paper's Table 2 writes its own version).
(basedraw
  (local_point (0 0 0))
  (model_point (0 0 0))
  (rotatex 0)
  (rotatey 0)
  (rotatez 0))

; A box from (0 0 0) to (width length height).
(box0
  (a-kind-of (basedraw))
  (draw (command "box" '(0 0 0)
                 (list (the 'width) (the 'length) (the 'height)))))

; A cylinder standing on the origin of the xy-plane, along +z.
(cyl
  (a-kind-of (basedraw))
  (draw (command "cylinder" '(0 0 0) (the 'radius) (the 'depth))))

; The paper's Table 1: a rectangle by its centre, width and height,
; drawn as a polyline from its lower-left corner.
(rect
  (center (0 0 0))
  (low_corner (list (- (car (the 'center))
                       (/ (the 'width) (float 2)))
                    (- (nth 1 (the 'center))
                       (/ (the 'height) (float 2)))
                    (nth 2 (the 'center))))
  (width 1)
  (height 1)
  (draw (command "line" (the 'low_corner)
                 (list (+ (car (the 'low_corner)) (the 'width))
                       (nth 1 (the 'low_corner))
                       (nth 2 (the 'low_corner)))
                 (list (+ (car (the 'low_corner)) (the 'width))
                       (+ (nth 1 (the 'low_corner)) (the 'height))
                       (nth 2 (the 'low_corner)))
                 (list (car (the 'low_corner))
                       (+ (nth 1 (the 'low_corner)) (the 'height))
                       (nth 2 (the 'low_corner)))
                 "")))

; A sphere of `radius` on the origin.
(sphere0
  (a-kind-of (basedraw))
  (draw (command "sphere" '(0 0 0) (the 'radius))))

; A cone of `radius` and `depth` standing on the origin, along +z.
(cone0
  (a-kind-of (basedraw))
  (draw (command "cone" '(0 0 0) (the 'radius) (the 'depth))))

; A frame-only link (a tool centre point, a sensor mount): fixed, nothing
; drawn, and a tiny explicit body so simulators take it without complaint.
(marker
  (a-kind-of (basedraw))
  (joint fixed)
  (mass 0.001)
  (inertia (1e-9 1e-9 1e-9)))
