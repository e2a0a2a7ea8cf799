#include "confgate_cyclone_types.h"

#include <string.h>

#include "confgate_msgs/msg/Detection.h"
#include "confgate_msgs/msg/GateStatus.h"
#include "confgate_msgs/msg/HeadingCommand.h"
#include "vision_msgs/msg/Detection2DArray.h"

/* idl/CMakeLists.txt compiles the appendable variants under these names. */
extern const dds_topic_descriptor_t confgate_msgs_msg_dds__Detection__appendable_desc;
extern const dds_topic_descriptor_t confgate_msgs_msg_dds__HeadingCommand__appendable_desc;
extern const dds_topic_descriptor_t confgate_msgs_msg_dds__GateStatus__appendable_desc;
extern const dds_topic_descriptor_t vision_msgs_msg_dds__Detection2DArray__appendable_desc;

const dds_topic_descriptor_t* confgate_cyclone_type(const char* dds_type_name) {
  if (strcmp(dds_type_name, "confgate_msgs::msg::dds_::Detection_") == 0)
    return &confgate_msgs_msg_dds__Detection__desc;
  if (strcmp(dds_type_name, "confgate_msgs::msg::dds_::HeadingCommand_") == 0)
    return &confgate_msgs_msg_dds__HeadingCommand__desc;
  if (strcmp(dds_type_name, "confgate_msgs::msg::dds_::GateStatus_") == 0)
    return &confgate_msgs_msg_dds__GateStatus__desc;
  if (strcmp(dds_type_name, "vision_msgs::msg::dds_::Detection2DArray_") == 0)
    return &vision_msgs_msg_dds__Detection2DArray__desc;
  return NULL;
}

const dds_topic_descriptor_t* confgate_cyclone_type_appendable(const char* dds_type_name) {
  if (strcmp(dds_type_name, "confgate_msgs::msg::dds_::Detection_") == 0)
    return &confgate_msgs_msg_dds__Detection__appendable_desc;
  if (strcmp(dds_type_name, "confgate_msgs::msg::dds_::HeadingCommand_") == 0)
    return &confgate_msgs_msg_dds__HeadingCommand__appendable_desc;
  if (strcmp(dds_type_name, "confgate_msgs::msg::dds_::GateStatus_") == 0)
    return &confgate_msgs_msg_dds__GateStatus__appendable_desc;
  if (strcmp(dds_type_name, "vision_msgs::msg::dds_::Detection2DArray_") == 0)
    return &vision_msgs_msg_dds__Detection2DArray__appendable_desc;
  return NULL;
}
