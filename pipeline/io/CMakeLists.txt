# cellmap's own readers of file formats that need no heavy dependency (core, Eigen, liblzf): the
# bytes are checked here before any library or allocation sees them. PCD; meshes (STL, PLY, OBJ:
# mesh.hpp, the one mesh reader of every command) and PLY clouds.
cellmap_library(io
  SOURCES
    file_bytes.cpp
    mesh.cpp
    obj.cpp
    pcd.cpp
    ply.cpp
    stl.cpp
    text_scan.cpp
  PUBLIC_DEPS cellmap::core)
if(CELLMAP_FUZZ)
  # LZF compiled in, with the fuzzer's sanitizers, so an overrun inside it is seen too; it is
  # Debian's source, not ours: no warnings for it.
  target_link_libraries(cellmap_io PRIVATE liblzf::embed)
  set_source_files_properties(${liblzf_SOURCES} PROPERTIES COMPILE_OPTIONS "-w")
else()
  target_link_libraries(cellmap_io PRIVATE liblzf::liblzf)
endif()
