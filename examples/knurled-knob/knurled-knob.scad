// A control knob: a drum 30 mm across and 20 mm tall with a boss for the shaft on top.
// Export: openscad --export-format binstl -o knurled-knob.stl knurled-knob.scad
$fn = 96;

radius = 15;
height = 20;
boss_radius = 6;
boss_height = 5;

union() {
    cylinder(h = height, r = radius);
    translate([0, 0, height - 0.01]) cylinder(h = boss_height, r = boss_radius);
}
