//! Mesh file formats. (Implemented in the mesh I/O work; placeholder module.)
