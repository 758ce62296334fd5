radius: .nan
