// A plant pot's outer shell: a drum 40 mm across and 30 mm tall (the example fills its side
// with brickwork from brick.png).
// Export: openscad --export-format binstl -o brick-pot.stl brick-pot.scad
$fn = 96;

radius = 20;
height = 30;

cylinder(h = height, r = radius);
