; A slider-crank in the x-y plane: the crank turns about z on the ground, the
; connecting rod hangs on the crank's end, and the slider runs along x on the
; ground; the slider's pin closes the loop onto the rod's end with a revolute
; joint about z. Drawn at home with the crank and rod along +x (the slider at
; its outer dead centre, x = crank + rod): with the crank at angle t the slider
; is at x = r cos(t) + sqrt(l^2 - r^2 sin^2(t)). Only the crank is driven.

(bar                                    ; a bar of `length` along its own x
  (a-kind-of (basedraw))
  (width 0.02)
  (draw (command "box" (list 0 (- (/ (the 'width) 2)) 0)
                 (list (the 'length) (/ (the 'width) 2) 0.01)))
  (velocity 5) (effort 10))

(ground
  (a-kind-of (basedraw))
  (children (crank slider))
  (crank_length 0.1) (rod_length 0.3)
  (draw (command "box" '(-0.05 -0.03 -0.03) '(0.5 0.03 -0.02))))

(crank
  (a-kind-of (bar))
  (parents (ground))
  (children (rod))
  (joint continuous)
  (driven t)                            ; the loop's one driven joint
  (length (the 'crank_length 'ground)))

(rod
  (a-kind-of (bar))
  (parents (crank))
  (length (the 'rod_length 'ground))
  (model_point (list (the 'length 'crank) 0 0.01)))

(slider
  (a-kind-of (basedraw))
  (parents (ground))
  (model_point (list (+ (the 'crank_length 'ground) (the 'rod_length 'ground)) 0 0))
  (joint prismatic)
  (axis (1 0 0))
  (limits (-0.25 0.05))                 ; metres along x from the outer dead centre
  (velocity 1) (effort 50)
  (draw (command "box" '(-0.03 -0.02 -0.02) '(0.03 0.02 0)))
  ; the slider's pin meets the rod's end, turning about z (not the slider's x)
  (closes ((rod (list (the 'length 'rod) 0 -0.01) (0 0 0))))
  (close_joint revolute)
  (close_axis (0 0 1)))
