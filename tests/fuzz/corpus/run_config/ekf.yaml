method: ekf
threads: 1
