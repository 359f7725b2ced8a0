gate_factor: 3
robustt: huber
