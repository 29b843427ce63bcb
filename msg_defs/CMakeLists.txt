cmake_minimum_required(VERSION 3.16)
project(paper_msgs C CXX)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

function(paper_msgs_fix_foreign_includes)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
  get_property(_targets DIRECTORY PROPERTY IMPORTED_TARGETS)
  foreach(_t IN LISTS _targets)
    get_target_property(_dirs ${_t} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _dirs)
      continue()
    endif()
    set(_new "")
    set(_changed FALSE)
    foreach(_d IN LISTS _dirs)
      if(NOT _d MATCHES "\\$<" AND NOT EXISTS "${_d}")
        set(_changed TRUE)
        if(_d MATCHES "numpy")
          list(APPEND _new ${Python3_NumPy_INCLUDE_DIRS})
        elseif(_d MATCHES "python3")
          list(APPEND _new ${Python3_INCLUDE_DIRS})
        endif()
      else()
        list(APPEND _new "${_d}")
      endif()
    endforeach()
    if(_changed)
      list(REMOVE_DUPLICATES _new)
      set_target_properties(${_t} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_new}")
    endif()
  endforeach()
endfunction()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Handle.msg"
  "msg/Handles.msg"
  "msg/TearPath.msg"
  "msg/PaperMesh.msg"
  "msg/SoundEvents.msg"
  "msg/AudioChunk.msg"
  DEPENDENCIES std_msgs geometry_msgs
)

# The pip ROS 2 wheels export CMake targets whose include directories name the
# machine that built them (e.g. /opt/python/cp311-cp311/include/python3.11 and
# its numpy include). Replace only paths that do not exist here with this
# interpreter's; on a normal ROS 2 install every path exists and nothing changes.
paper_msgs_fix_foreign_includes()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
