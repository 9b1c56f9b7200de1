# rospy's logging configuration when the ros1 transport starts rospy: change nothing, so that
# the process's own logging setup stays (rospy's loggers propagate to it).
version: 1
incremental: true
