delta: .nan
