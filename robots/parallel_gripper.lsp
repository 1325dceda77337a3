; A parallel-jaw gripper in the x-y plane, its fingers along +y. On each side
; of the palm a crank and a parallel link of the same length turn about z on
; pivots 0.03 m apart along x; the finger hangs on the crank's end and closes
; the parallelogram onto the link's end with a revolute joint about z. The
; finger is the parallelogram's fourth side: it stays parallel to the palm
; (the side between the pivots) and translates on the crank's circle,
; pivot + length (cos t, sin t), t the crank's angle from the palm's x.
; One actuator: the left crank is driven and the right crank mirrors it with a
; mimic (factor -1, as a gear pair would), so the jaws close symmetrically and
; the two loops have one degree of freedom together, the left crank's. (Both
; cranks driven would be two degrees of freedom, a jaw each.)
; Drawn at home with every bar along +y (t = 90 deg).

(bar                                    ; a bar of `length` along its own x
  (a-kind-of (basedraw))
  (width 0.01)
  (draw (command "box" (list 0 (- (/ (the 'width) 2)) 0)
                 (list (the 'length) (/ (the 'width) 2) 0.005)))
  (velocity 3) (effort 5))

(palm
  (a-kind-of (basedraw))
  (children (crank_l link_l crank_r link_r))
  (bar_length 0.05)                     ; crank and link, pivot to pivot
  (inner 0.015) (outer 0.045)           ; the pivots' distance from the middle
  (draw (command "box" '(-0.06 -0.03 -0.01) '(0.06 0 0))))

(crank                                  ; a crank along +y at home
  (a-kind-of (bar))
  (length (the 'bar_length 'palm))
  (rotatez 90)
  (limits (-45 45)))

(parallel_link                          ; the parallelogram's passive side
  (a-kind-of (bar))
  (length (the 'bar_length 'palm))
  (rotatez 90)
  (limits (-60 60)))

(finger                                 ; across the crank and link ends, a jaw up +y
  (a-kind-of (basedraw))
  (model_point (list (the 'bar_length 'palm) 0 0.005))
  (rotatez -90)                         ; the palm's orientation at home
  (limits (-60 60))
  (velocity 3) (effort 5))

(crank_l
  (parents (palm))
  (a-kind-of (crank))
  (children (finger_l))
  (model_point (list (- (the 'inner 'palm)) 0 0))
  (driven t))                           ; the gripper's one actuator

(link_l
  (parents (palm))
  (a-kind-of (parallel_link))
  (model_point (list (- (the 'outer 'palm)) 0 0)))

(finger_l
  (a-kind-of (finger))
  (parents (crank_l))
  (draw ((command "box" '(-0.035 -0.005 0) '(0.005 0.005 0.005))
         (command "box" '(-0.005 0 0) '(0.005 0.06 0.01))))
  ; the finger's outer end meets the link's end, turning about z
  (closes ((link_l (list (the 'bar_length 'palm) 0 0.005) (-0.03 0 0)))))

(crank_r
  (parents (palm))
  (a-kind-of (crank))
  (children (finger_r))
  (model_point (list (the 'inner 'palm) 0 0))
  (mimic (crank_l -1 0)))               ; mirrors the left crank: the jaws close together

(link_r
  (parents (palm))
  (a-kind-of (parallel_link))
  (model_point (list (the 'outer 'palm) 0 0)))

(finger_r
  (a-kind-of (finger))
  (parents (crank_r))
  (draw ((command "box" '(-0.005 -0.005 0) '(0.035 0.005 0.005))
         (command "box" '(-0.005 0 0) '(0.005 0.06 0.01))))
  (closes ((link_r (list (the 'bar_length 'palm) 0 0.005) (0.03 0 0)))))
