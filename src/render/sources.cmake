target_sources(scanfit PRIVATE src/render/view.cpp src/render/frame.cpp src/render/reflection.cpp src/render/image.cpp
                               src/render/font.cpp src/render/colormap.cpp src/render/defaults.cpp src/render/picture.cpp)
