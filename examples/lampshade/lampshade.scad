// A straight lampshade: a tube with a 2 mm wall, open at both ends.
// Export: openscad --export-format binstl -o lampshade.stl lampshade.scad
$fn = 120;

height = 90;
outer_radius = 45;
wall = 2;

difference() {
    cylinder(h = height, r = outer_radius);
    translate([0, 0, -1]) cylinder(h = height + 2, r = outer_radius - wall);
}
