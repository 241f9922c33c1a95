// A handlebar grip: a tube 120 mm long with a flange at the inner end.
// Export: openscad --export-format binstl -o grip.stl grip.scad
$fn = 96;

length = 120;
outer_radius = 16;
inner_radius = 11.5;
flange_radius = 21;
flange_thickness = 5;

difference() {
    union() {
        cylinder(h = length, r = outer_radius);
        cylinder(h = flange_thickness, r = flange_radius);
    }
    translate([0, 0, -1]) cylinder(h = length + 2, r = inner_radius);
}
