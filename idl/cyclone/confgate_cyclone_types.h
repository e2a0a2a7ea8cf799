/* Cyclone DDS type descriptors of the ROS-visible types, by ROS 2 DDS type
 * name. Their generated headers share file names with Fast DDS's
 * (confgate_msgs/msg/Detection.h), so only this lookup is public. */
#ifndef CONFGATE_CYCLONE_TYPES_H
#define CONFGATE_CYCLONE_TYPES_H

#include "dds/dds.h"

#ifdef __cplusplus
extern "C" {
#endif

/* "confgate_msgs::msg::dds_::Detection_" -> its descriptor; NULL when unknown. */
const dds_topic_descriptor_t* confgate_cyclone_type(const char* dds_type_name);
/* The same type as appendable (no @final: the extensibility other vendors
 * give rosidl's IDL), which a final type's endpoint does not match. */
const dds_topic_descriptor_t* confgate_cyclone_type_appendable(const char* dds_type_name);

#ifdef __cplusplus
}
#endif
#endif
