# A fixed 12000 m -> 200 m descent onto the canyon floor with a wall in view (the descent of
# docs/sim.md's contact sheet): the same trajectory for every seed, so renders and front-end
# runs over it can be compared. Sensors keep their paper defaults (config/mahd.yaml lists them).
#   sirvio_sim --config config/canyon_descent.yaml --seed 7 --out DIR --threads 2
sim:
  mode: images
  duration: 0         # the whole descent
  trajectory:
    type: descent
    landing_xy: [15000, -3000]        # m, on the canyon floor
    horizontal_velocity: [12, -9]     # m/s
    start_altitude: 12000             # m above the landing point
    end_altitude: 200                 # m above the ground at the end
    vertical_velocity: -56            # m/s
  noise:
    image_sigma: 1
