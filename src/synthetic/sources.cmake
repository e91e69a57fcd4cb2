target_sources(scanfit PRIVATE src/synthetic/building.cpp src/synthetic/generate.cpp src/synthetic/hood.cpp src/synthetic/panel.cpp src/synthetic/primitives.cpp
                               src/synthetic/sampling.cpp src/synthetic/scene.cpp src/synthetic/score.cpp)
