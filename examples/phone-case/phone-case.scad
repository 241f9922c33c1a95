// A phone case back: a rounded slab 150 x 75 mm, 3 mm thick, with rounded edges, and a
// raised rim around the front.
// Export: openscad --export-format binstl -o phone-case.stl phone-case.scad
$fn = 48;

length = 150;
width = 75;
corner = 9;
thickness = 3;
rim = 1.6;
rim_height = 7;

module rounded_rect(l, w, r, h) {
    hull() {
        for (x = [r, l - r], y = [r, w - r])
            translate([x, y, 0]) cylinder(h = h, r = r);
    }
}

difference() {
    rounded_rect(length, width, corner, rim_height);
    translate([rim, rim, thickness])
        rounded_rect(length - 2 * rim, width - 2 * rim, corner - rim, rim_height);
}
