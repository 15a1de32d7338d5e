// The scene walk of a program without a compiled one: empty, so sdf.lib.glsl's interpreter
// of the node records is the walk. render::Renderer compiles small scenes' trees into their
// own straight-line walk (render::compiledWalkCode) and includes that here in its place,
// with WALK_COMPILED defined.
