# pose.v1: C++ messages and gRPC stubs (pose_proto), and the Python stubs for clients/python,
# all generated at build time with Debian's protoc and gRPC plugins.
set(proto_src ${CMAKE_CURRENT_SOURCE_DIR}/pose/v1/pose.proto)
set(gen_dir ${PROJECT_BINARY_DIR}/proto_gen)
set(cpp_out ${gen_dir}/pose/v1/pose.pb.cc ${gen_dir}/pose/v1/pose.pb.h
            ${gen_dir}/pose/v1/pose.grpc.pb.cc ${gen_dir}/pose/v1/pose.grpc.pb.h)
add_custom_command(
  OUTPUT ${cpp_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND protobuf::protoc -I ${CMAKE_CURRENT_SOURCE_DIR} --cpp_out=${gen_dir} --grpc_out=${gen_dir}
          --plugin=protoc-gen-grpc=${POSE_GRPC_CPP_PLUGIN} ${proto_src}
  DEPENDS ${proto_src}
  COMMENT "protoc: pose/v1/pose.proto (C++)")

add_library(pose_proto STATIC ${gen_dir}/pose/v1/pose.pb.cc ${gen_dir}/pose/v1/pose.grpc.pb.cc)
add_library(pose::proto ALIAS pose_proto)
# Generated code: include as system headers so the project's warnings do not apply.
target_include_directories(pose_proto SYSTEM PUBLIC $<BUILD_INTERFACE:${gen_dir}>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(pose_proto PROPERTIES EXPORT_NAME proto)
target_link_libraries(pose_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)

# Python: <build>/python/pose/v1/pose_pb2.py and pose_pb2_grpc.py, and a copy of the
# clients/python wrapper package, so that PYTHONPATH=<build>/python is all a script needs.
set(py_dir ${PROJECT_BINARY_DIR}/python)
set(py_out ${py_dir}/pose/v1/pose_pb2.py ${py_dir}/pose/v1/pose_pb2_grpc.py)
add_custom_command(
  OUTPUT ${py_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${py_dir}
  COMMAND protobuf::protoc -I ${CMAKE_CURRENT_SOURCE_DIR} --python_out=${py_dir} --grpc_python_out=${py_dir}
          --plugin=protoc-gen-grpc_python=${POSE_GRPC_PYTHON_PLUGIN} ${proto_src}
  COMMAND ${CMAKE_COMMAND} -E touch ${py_dir}/pose/__init__.py ${py_dir}/pose/v1/__init__.py
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/clients/python/pose_client ${py_dir}/pose_client
  DEPENDS ${proto_src} ${PROJECT_SOURCE_DIR}/clients/python/pose_client/__init__.py
  COMMENT "protoc: pose/v1/pose.proto (Python)")
add_custom_target(pose_python_stubs ALL DEPENDS ${py_out})
