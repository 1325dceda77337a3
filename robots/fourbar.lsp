; A crank-rocker four-bar linkage in the x-y plane (Grashof: the crank, the
; shortest bar, turns fully). The ground bar is the root; the crank and the
; rocker turn on it about z; the coupler hangs on the crank's end, and the
; rocker's end closes the loop onto the coupler's end with a revolute joint.
; It is drawn closed, crank along +x: each bar lies along its own x axis, its
; angle computed from the bar lengths (the triangle crank end, rocker pivot,
; coupler end). Only the crank is driven: a four-bar has one degree of freedom.

(bar                                    ; a bar of `length` along its own x
  (a-kind-of (basedraw))
  (width 0.02)
  (draw (command "box" (list 0 (- (/ (the 'width) 2)) 0)
                 (list (the 'length) (/ (the 'width) 2) 0.01)))
  (velocity 5) (effort 10))

(ground
  (a-kind-of (bar))
  (children (crank rocker))
  (length 0.4)                          ; pivot to pivot
  (crank_length 0.1) (coupler_length 0.35) (rocker_length 0.3)
  ; the coupler end at home, from the crank's end along the bar from it to the
  ; rocker's pivot (a) and across it (h)
  (span (- (the 'length) (the 'crank_length)))
  (along (/ (+ (* (the 'coupler_length) (the 'coupler_length))
               (- (* (the 'rocker_length) (the 'rocker_length)))
               (* (the 'span) (the 'span)))
            (* 2 (the 'span))))
  (across (sqrt (- (* (the 'coupler_length) (the 'coupler_length))
                   (* (the 'along) (the 'along)))))
  (draw (command "box" '(0 -0.01 -0.02) '(0.4 0.01 -0.01))))

(crank
  (a-kind-of (bar))
  (parents (ground))
  (children (coupler))
  (joint continuous)
  (driven t)                            ; the loop's one driven joint
  (length (the 'crank_length 'ground)))

(coupler
  (a-kind-of (bar))
  (parents (crank))
  (joint continuous)                    ; turns a full turn against the crank
  (length (the 'coupler_length 'ground))
  (model_point (list (the 'length 'crank) 0 0.01))
  (rotatez (rad (atan (the 'across 'ground) (the 'along 'ground)))))

(rocker
  (a-kind-of (bar))
  (parents (ground))
  (length (the 'rocker_length 'ground))
  (model_point (list (the 'length 'ground) 0 0))
  (rotatez (rad (atan (the 'across 'ground) (- (the 'along 'ground) (the 'span 'ground)))))
  (limits (-180 180))
  ; the rocker's end meets the coupler's end, turning about z
  (closes ((coupler (list (the 'length 'coupler) 0 -0.01) (list (the 'length) 0 0))))
  (close_joint revolute))
