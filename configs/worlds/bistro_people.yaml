# swivel world "bistro_people": the bistro (bistro.pgm) with people and a cart moving in it.
# Written by hand over the generated bistro map; `movers` is swivel's own key (model::map_io::yaml):
# discs walking looped paths, radius m, speed m/s, path [[x, y], ...] closed from last to first.
image: bistro.pgm
resolution: 0.05
origin: [-0.5, -0.5, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
start: [2.0, 8.0, 0.0]
movers:
  # A waiter circling the dining hall between the two rows of tables and around them.
  - radius: 0.25
    speed: 1.0
    path: [[2.0, 3.3], [14.0, 3.3], [14.0, 6.8], [2.0, 6.8]]
  # A guest walking along the bar and back.
  - radius: 0.25
    speed: 0.8
    path: [[3.0, 8.4], [11.5, 8.4]]
  # A cart pushed round the kitchen's prep table.
  - radius: 0.3
    speed: 0.5
    path: [[12.6, 10.2], [14.7, 10.2], [14.7, 12.2], [12.6, 12.2]]
