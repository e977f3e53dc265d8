cmake_minimum_required(VERSION 3.16)
project(tf2_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)
# the PyPI wheels' exported Python targets name the include folders of the machine that built them
execute_process(COMMAND "${Python3_EXECUTABLE}" -c
  "import sysconfig, numpy; print(sysconfig.get_paths()['include'] + ';' + numpy.get_include())"
  OUTPUT_VARIABLE _py_includes OUTPUT_STRIP_TRAILING_WHITESPACE)
foreach(_pkg builtin_interfaces std_msgs geometry_msgs service_msgs)
  if(TARGET ${_pkg}::${_pkg}__rosidl_generator_py)
    set_target_properties(${_pkg}::${_pkg}__rosidl_generator_py PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${_py_includes}")
  endif()
endforeach()
rosidl_generate_interfaces(${PROJECT_NAME} "msg/TFMessage.msg" DEPENDENCIES geometry_msgs)
ament_package()
