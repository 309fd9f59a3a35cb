//! Sample patterns shared by all pixels and the per-pixel toroidal shifts (Cranley-Patterson
//! rotation) that decorrelate them: blue (a tiled mask), white (iid) or none.
