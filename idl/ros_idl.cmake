# Rewrites confgate's IDL with ROS 2's DDS type names, the way rosidl does for
# its middlewares: every struct X in pkg::msg becomes pkg::msg::dds_::X_.
# Fast DDS does the same internally with -typeros2; a Cyclone DDS peer needs
# the names spelled out. Invoked as cmake -DIN=... -DOUT=... -P ros_idl.cmake
file(READ ${IN} text)
string(REGEX REPLACE "struct ([A-Za-z0-9]+)" "struct \\1_" text "${text}")
string(REGEX REPLACE "module ([A-Za-z0-9]+)_Constants" "module \\1_Constants" text "${text}")
string(REPLACE "builtin_interfaces::msg::Time" "builtin_interfaces::msg::dds_::Time_" text "${text}")
string(REPLACE "std_msgs::msg::Header" "std_msgs::msg::dds_::Header_" text "${text}")
# Open dds_ right after "module msg {" and close it before the end of msg.
string(REPLACE "module msg {" "module msg { module dds_ {" text "${text}")
string(REGEX REPLACE "};[ \t\r\n]*};[ \t\r\n]*(#endif[^\n]*\n)?$" "}; };\n};\n\\1" text "${text}")
file(WRITE ${OUT} "${text}")
