target_sources(scanfit PRIVATE src/io/format.cpp src/io/read.cpp src/io/write.cpp src/io/faces.cpp src/io/lzf.cpp
                               src/io/ply.cpp src/io/stl.cpp src/io/obj.cpp src/io/off.cpp src/io/xyz.cpp src/io/pcd.cpp
                               src/io/coordinates.cpp)
