// A turtle-like shell: a flattened dome on a low plinth, with four stubby legs and a head.
// Export: openscad --export-format binstl -o turtle.stl turtle.scad
$fn = 64;

shell_radius = 40;
shell_height = 22;

union() {
    // The shell: the upper half of a squashed sphere.
    intersection() {
        scale([1, 0.8, shell_height / shell_radius]) sphere(r = shell_radius);
        translate([-50, -50, 0]) cube([100, 100, 40]);
    }
    // Plinth.
    translate([0, 0, -2]) scale([1, 0.8, 1]) cylinder(h = 2, r = shell_radius);
    // Legs and head.
    for (a = [40, 140, 220, 320])
        rotate([0, 0, a]) translate([shell_radius * 0.85, 0, -2]) scale([1.3, 0.8, 1]) cylinder(h = 6, r = 7);
    translate([shell_radius * 1.05, 0, 2]) scale([1.4, 1, 0.8]) sphere(r = 9);
}
