target_sources(scanfit PRIVATE src/fitting/height_field.cpp src/fitting/curvature.cpp src/fitting/bezier.cpp
                               src/fitting/spline.cpp src/fitting/surface.cpp src/fitting/primitive_fit.cpp
                               src/fitting/surface_json.cpp src/fitting/surface_model.cpp)
